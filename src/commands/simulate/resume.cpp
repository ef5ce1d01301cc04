// The --resume check of a simulate study (study.hpp): the scenario must be the one the run was
// written for, and the items it finished are read back.
#include <filesystem>

#include "commands/simulate/study.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"

namespace vedem::simulate_command {

namespace {

// The first key path where a and b differ ("" when equal), for the --resume check.
std::string first_difference(const json& a, const json& b, const std::string& path) {
  if (a.is_number() && b.is_number())
    return a == b ? "" : path;  // 5 read back as unsigned equals int 5
  if (a.type() != b.type()) return path;
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (!b.contains(it.key())) return path + (path.empty() ? "" : ".") + it.key();
      const std::string d =
          first_difference(it.value(), b[it.key()], path + (path.empty() ? "" : ".") + it.key());
      if (!d.empty()) return d;
    }
    for (auto it = b.begin(); it != b.end(); ++it)
      if (!a.contains(it.key())) return path + (path.empty() ? "" : ".") + it.key();
    return "";
  }
  if (a.is_array()) {
    if (a.size() != b.size()) return path;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string d = first_difference(a[i], b[i], path + "[" + std::to_string(i) + "]");
      if (!d.empty()) return d;
    }
    return "";
  }
  return a == b ? "" : path;
}

json at_path(const json& j, const std::string& path) {
  // path as first_difference writes it: keys joined by '.', array indices in brackets.
  const json* cur = &j;
  std::size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '.') {
      ++i;
      continue;
    }
    if (path[i] == '[') {
      const std::size_t e = path.find(']', i);
      const std::size_t k = std::stoul(path.substr(i + 1, e - i - 1));
      if (!cur->is_array() || k >= cur->size()) return json("(absent)");
      cur = &(*cur)[k];
      i = e + 1;
      continue;
    }
    std::size_t e = path.find_first_of(".[", i);
    if (e == std::string::npos) e = path.size();
    const std::string key = path.substr(i, e - i);
    if (!cur->is_object() || !cur->contains(key)) return json("(absent)");
    cur = &(*cur)[key];
    i = e;
  }
  return *cur;
}

}  // namespace

void Study::read_resumed_items() {
  if (!opt_.resume || !std::filesystem::exists(summary_path_)) return;
  json old;
  try {
    old = json::parse(io::read_text_file(summary_path_));
  } catch (const json::exception& e) {
    throw Error("--resume: " + summary_path_ + " is not valid JSON (" + e.what() + ")");
  }
  if (!old.contains("inputs"))
    throw Error("--resume: " + summary_path_ + " has no \"inputs\"; not a vedem simulate run");
  json a = old["inputs"], b = inputs_;
  a.erase("source");
  b.erase("source");
  const std::string d = first_difference(a, b, "");
  if (!d.empty())
    throw Error("--resume: the scenario differs from the one " + summary_path_ +
                " was written for: " + d + " was " + at_path(a, d).dump() + ", now " +
                at_path(b, d).dump() +
                "; rerun with --overwrite instead of --resume (a fresh run) or with another --out");
  resuming_ = true;
  for (std::size_t i = 0; i < items_.size(); ++i) {
    const std::filesystem::path f = items_dir_ / (items_[i].id + ".json");
    if (!std::filesystem::exists(f)) continue;
    json r;
    try {
      r = json::parse(io::read_text_file(f.string()));
    } catch (const json::exception& e) {
      throw Error("--resume: " + f.string() + " is not valid JSON (" + e.what() + ")");
    }
    if (r.value("status", "") == "ok" && r.value("inputs", json()) == items_[i].inputs)
      results_[i] = r;
  }
}

}  // namespace vedem::simulate_command
