#include "vedem/calibrate/data_files.hpp"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "vedem/calibrate/ampt_summary.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"

namespace vedem::calibrate {

namespace {

// Shell-style match of '*' (any run) and '?' (one character); no other special characters.
bool matches(const std::string& pat, const std::string& name) {
  std::size_t p = 0, n = 0, star = std::string::npos, back = 0;
  while (n < name.size()) {
    if (p < pat.size() && (pat[p] == '?' || pat[p] == name[n])) {
      ++p;
      ++n;
    } else if (p < pat.size() && pat[p] == '*') {
      star = p++;
      back = n;
    } else if (star != std::string::npos) {
      p = star + 1;
      n = ++back;
    } else {
      return false;
    }
  }
  while (p < pat.size() && pat[p] == '*') ++p;
  return p == pat.size();
}

}  // namespace

bool is_glob(const std::string& spec) { return spec.find_first_of("*?") != std::string::npos; }

std::vector<std::string> expand_glob(const std::string& pattern) {
  const std::filesystem::path pp(pattern);
  const std::string name = pp.filename().string();
  const std::filesystem::path dir = pp.has_parent_path() ? pp.parent_path() : ".";
  if (is_glob(dir.string()))
    throw Error("--data '" + pattern +
                "': wildcards ('*', '?') are allowed in the file name only, not in the directory");
  std::error_code ec;
  std::filesystem::directory_iterator it(dir, ec), end;
  if (ec)
    throw Error("--data '" + pattern + "': cannot list directory " + dir.string() + ": " +
                ec.message());
  std::vector<std::string> out;
  for (; it != end; it.increment(ec)) {
    if (ec) throw Error("--data '" + pattern + "': listing " + dir.string() + ": " + ec.message());
    if (it->is_regular_file() && matches(name, it->path().filename().string()))
      out.push_back((pp.has_parent_path() ? it->path() : it->path().filename()).string());
  }
  if (out.empty()) throw Error("--data '" + pattern + "': no file matches the pattern");
  std::sort(out.begin(), out.end());
  return out;
}

Dataset read_measured_data(const std::string& spec, std::string* description) {
  if (!is_glob(spec)) {
    const std::string text = io::read_text_file(spec);
    if (is_ampt_summary(text)) return read_ampt_summaries({spec}, spec, description);
    return parse_dataset(text, spec);
  }
  const std::vector<std::string> files = expand_glob(spec);
  for (const auto& f : files)
    if (!is_ampt_summary(io::read_text_file(f)))
      throw Error(f + ":1: matched by --data '" + spec +
                  "' but not an AMPT summary (its first line must be 'Test Information'); a "
                  "pattern reads AMPT summaries only");
  return read_ampt_summaries(files, spec, description);
}

}  // namespace vedem::calibrate
