#!/usr/bin/env bash
# The whole test suite: installs what is missing, checks the formatting (clang-format on every C++
# file), builds (Release) and runs every test and verification case with ctest, then does the same
# in a build with AddressSanitizer and UBSan (float-cast-overflow included).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/check-format.sh
jobs=$(nproc)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVEDEM_SANITIZE=ON
cmake --build build-asan -j"$jobs"
# Everything again under the sanitizers (the frequency-domain identity sweeps included: with the
# preconditioned GMRES solver all four identity cases take 44 s under ASan/UBSan here).
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j"$jobs"
