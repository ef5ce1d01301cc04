// Output directories of the commands (output_dir.hpp).
#include "vedem/run/output_dir.hpp"

#include <unistd.h>

#include <nlohmann/json.hpp>
#include <system_error>

#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"

namespace vedem {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

void collect_paths(const json& j, std::vector<std::string>& out) {
  if (j.is_string()) {
    out.push_back(j.get<std::string>());
  } else if (j.is_array() || j.is_object()) {
    for (const auto& v : j) collect_paths(v, out);
  }
}

// p (as a summary lists it) relative to dir, or empty when it is not inside dir.
fs::path inside(const fs::path& dir, const std::string& p) {
  std::error_code ec;
  const fs::path abs_dir = fs::weakly_canonical(dir, ec);
  fs::path abs_p = fs::path(p);
  if (abs_p.is_relative() && !fs::exists(abs_p, ec)) abs_p = dir / abs_p;
  abs_p = fs::weakly_canonical(abs_p, ec);
  const fs::path rel = abs_p.lexically_relative(abs_dir);
  if (rel.empty() || *rel.begin() == ".." || rel == ".") return {};
  return rel;
}

std::set<fs::path> tree_of(const fs::path& dir, const fs::path& skip) {
  std::set<fs::path> s;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path() == skip) {
      it.disable_recursion_pending();
      continue;
    }
    s.insert(it->path().lexically_relative(dir));
  }
  return s;
}

}  // namespace

std::vector<std::string> summary_listed_files(const std::string& summary_path) {
  std::vector<std::string> out;
  try {
    const json j = json::parse(io::read_text_file(summary_path));
    if (j.is_object() && j.contains("files")) collect_paths(j["files"], out);
  } catch (const std::exception&) {
    // not a readable summary: it lists nothing
  }
  return out;
}

bool holds_vedem_run(const std::string& dir) {
  const fs::path s = fs::path(dir) / "summary.json";
  std::error_code ec;
  if (!fs::is_regular_file(s, ec)) return false;
  try {
    const json j = json::parse(io::read_text_file(s.string()));
    return j.is_object() && j.contains("vedem_version") && j.contains("command");
  } catch (const std::exception&) {
    return false;
  }
}

void check_output_dir(const std::string& dir, const std::string& command,
                      const OutputDirPolicy& policy) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw Error("--out = \"" + dir + "\": exists and is not a directory");
  if (holds_vedem_run(dir) && !policy.resume && !policy.overwrite)
    throw Error(
        "--out = \"" + dir + "\" holds the outputs of a previous vedem run (" +
        (fs::path(dir) / "summary.json").string() + "); " + command +
        " does not mix or delete them: " +
        (policy.resume_allowed ? "rerun with --resume to continue that run, or " : "rerun ") +
        "with --overwrite to replace it (removes only the files its summary.json lists), "
        "or choose another --out");
}

OutputDir::OutputDir(std::string dir, std::string command, const OutputDirPolicy& policy)
    : dir_(std::move(dir)) {
  check_output_dir(dir_.string(), command, policy);
  std::error_code ec;
  if (holds_vedem_run(dir_.string()) && !policy.resume) move_old_run_aside();
  if (!fs::exists(dir_, ec)) {
    fs::create_directories(dir_, ec);
    if (ec)
      throw Error("--out = \"" + dir_.string() +
                  "\": cannot create the directory: " + ec.message());
    created_ = true;
  }
  before_ = tree_of(dir_, aside_);
}

void OutputDir::move_old_run_aside() {
  std::vector<std::string> listed = summary_listed_files((dir_ / "summary.json").string());
  listed.push_back((dir_ / "summary.json").string());
  aside_ = dir_ / (".vedem-replaced-" + std::to_string(::getpid()));
  std::error_code ec;
  for (const std::string& p : listed) {
    const fs::path rel = inside(dir_, p);
    if (rel.empty() || !fs::is_regular_file(dir_ / rel, ec)) continue;
    fs::create_directories((aside_ / rel).parent_path(), ec);
    fs::rename(dir_ / rel, aside_ / rel, ec);
    if (ec)
      throw Error("--overwrite: cannot move " + (dir_ / rel).string() + " aside: " + ec.message());
    moved_.push_back(rel);
  }
}

void OutputDir::commit() {
  if (committed_) return;
  committed_ = true;
  std::error_code ec;
  if (!aside_.empty()) fs::remove_all(aside_, ec);
  // the old run's subdirectories (items/, checkpoints/ ...) left empty by the move
  for (const fs::path& rel : moved_)
    for (fs::path d = rel.parent_path(); !d.empty(); d = d.parent_path()) {
      if (!fs::is_empty(dir_ / d, ec)) break;
      fs::remove(dir_ / d, ec);
    }
}

OutputDir::~OutputDir() {
  if (!committed_) roll_back();
}

void OutputDir::roll_back() noexcept {
  std::error_code ec;
  // the files and directories this run created, deepest first
  const std::set<fs::path> now = tree_of(dir_, aside_);
  for (auto it = now.rbegin(); it != now.rend(); ++it)
    if (!before_.count(*it) && !fs::is_directory(dir_ / *it, ec)) fs::remove(dir_ / *it, ec);
  for (auto it = now.rbegin(); it != now.rend(); ++it)
    if (!before_.count(*it) && fs::is_directory(dir_ / *it, ec) && fs::is_empty(dir_ / *it, ec))
      fs::remove(dir_ / *it, ec);
  for (const fs::path& rel : moved_) {
    fs::create_directories((dir_ / rel).parent_path(), ec);
    fs::rename(aside_ / rel, dir_ / rel, ec);
  }
  if (!aside_.empty()) fs::remove_all(aside_, ec);
  if (created_ && fs::is_empty(dir_, ec)) fs::remove(dir_, ec);
}

}  // namespace vedem
