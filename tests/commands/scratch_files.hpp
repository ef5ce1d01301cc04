// Scratch directories and files for the program tests: a fresh directory per test and process,
// and a text file written atomically with its parent directories.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

#include "vedem/io/atomic_file.hpp"

namespace vedem::testing {

// An empty directory <tmp>/vedem_test_<name>_<pid> (removed first if it exists).
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                  ("vedem_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline void write(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  io::write_file_atomic(p.string(), text);
}

}  // namespace vedem::testing
