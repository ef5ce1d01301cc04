// vedem::OutputDir: the output directory of one command run, complete or absent.
// Rules (README "What vedem refuses, and what it never loses"):
//   - A directory that holds a previous vedem run (DIR/summary.json with "vedem_version" and
//     "command") is refused unless OutputDirPolicy::overwrite (--overwrite) or, where the command
//     can continue a run (simulate), OutputDirPolicy::resume (--resume); the message names them.
//   - --overwrite removes only what vedem wrote: the files listed in the old summary's "files"
//     (an array of paths or an object of paths) and summary.json itself, never a foreign file.
//     The old files are moved aside first and deleted at commit(): a run that fails leaves the old
//     run intact; a run that succeeds replaces it fully (no stale file of the old run survives).
//   - A run that fails (the OutputDir is destroyed without commit()) removes every file it created
//     in DIR (anything not there when it started) and the subdirectories it created, then puts the
//     old run's files back.
// No units.
#pragma once

#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace vedem {

struct OutputDirPolicy {
  bool overwrite = false;       // --overwrite: replace a previous vedem run
  bool resume = false;          // --resume: continue it (the command checks it is the same run)
  bool resume_allowed = false;  // the command has --resume (named in the refusal)
};

// The files a vedem summary.json lists under "files" (array or object of path strings; nested
// arrays and objects are walked), as written.
std::vector<std::string> summary_listed_files(const std::string& summary_path);

// True when dir/summary.json is a vedem summary (an object with "vedem_version" and "command").
bool holds_vedem_run(const std::string& dir);

// The refusals of OutputDir's constructor alone (dir exists and is not a directory; dir holds a
// previous run without --overwrite or --resume), creating and moving nothing: a command that
// computes for long before it writes calls this first, so a refused --out costs no work.
void check_output_dir(const std::string& dir, const std::string& command,
                      const OutputDirPolicy& policy);

class OutputDir {
 public:
  // Applies the rules above for `command` ("vedem fit" ...) and creates dir when missing. Throws
  // vedem::Error naming dir, the old summary and the options.
  OutputDir(std::string dir, std::string command, const OutputDirPolicy& policy);
  ~OutputDir();  // without commit(): the failed run's files are removed, the old run restored
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  // The run succeeded (or, for simulate, its outputs are now the record): the old run's files
  // moved aside are deleted.
  void commit();
  bool replaced_old_run() const { return !moved_.empty(); }

 private:
  void move_old_run_aside();
  void roll_back() noexcept;

  std::filesystem::path dir_, aside_;
  bool created_ = false, committed_ = false;
  std::set<std::filesystem::path> before_;    // files and directories there at the start
  std::vector<std::filesystem::path> moved_;  // the old run's files, relative to dir_
};

}  // namespace vedem
