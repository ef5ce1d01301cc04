// The vedem program for the tests that run it as a user would (test_cli.cpp, test_bench_mpi.cpp,
// test_distributed.cpp, test_endurance.cpp): its path, built beside the test binary, a shell
// command's exit status, and what the 2-rank tests need. A test that needs the program or MPI
// fails when it is missing, naming what is missing: building test_commands builds the program
// (CMakeLists.txt), and the CI installs Open MPI.
#pragma once

#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "vedem/run/work_queue.hpp"

namespace vedem::testing {

// Runs cmd with /bin/sh (std::system); its exit status, or -1 when it did not exit normally.
inline int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// <directory of this test binary>/vedem; the calling test fails when it is not there.
inline std::string vedem_program() {
  const std::filesystem::path p =
      std::filesystem::read_symlink("/proc/self/exe").parent_path() / "vedem";
  if (!std::filesystem::exists(p))
    FAIL("the vedem program is missing: " << p.string()
                                          << " (build the vedem_cli target; building "
                                             "test_commands builds it)");
  return p.string();
}

// True when mpirun is on PATH.
inline bool mpirun_found() { return sh("command -v mpirun >/dev/null 2>&1") == 0; }

// For the tests of 2-rank runs ([mpi]): vedem built with MPI and mpirun on PATH, else the calling
// test fails. (A build without MPI leaves the [mpi] tests out of CTest: CMakeLists.txt.)
inline void require_mpi() {
  if (!vedem::mpi_built())
    FAIL("vedem is built without MPI (VEDEM_MPI=OFF or no MPI found): a 2-rank test cannot run");
  if (!mpirun_found()) FAIL("mpirun is not on PATH: install Open MPI (Debian: openmpi-bin)");
}

}  // namespace vedem::testing
