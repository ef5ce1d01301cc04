// The vedem program for the tests that run it as a user would (test_cli.cpp, test_bench_mpi.cpp,
// test_distributed.cpp, test_endurance.cpp): its path, built beside the test binary, and a shell
// command's exit status.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace vedem::testing {

// <directory of this test binary>/vedem, or "" when it was not built.
inline std::string vedem_program() {
  const std::filesystem::path p =
      std::filesystem::read_symlink("/proc/self/exe").parent_path() / "vedem";
  return std::filesystem::exists(p) ? p.string() : std::string();
}

// Runs cmd with /bin/sh (std::system); its exit status, or -1 when it did not exit normally.
inline int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace vedem::testing
