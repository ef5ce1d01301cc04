// PNG plots through gnuplot (plot.hpp).
#include "vedem/run/plot.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "vedem/io/atomic_file.hpp"

namespace vedem {

namespace {

bool gnuplot_accepts(const std::string& commands) {
  const std::string cmd = "gnuplot -e " + std::string("\"") + commands + "\" >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

std::optional<std::string> find_terminal() {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) return std::nullopt;
  if (gnuplot_accepts("set terminal pngcairo")) return std::string("pngcairo");
  if (gnuplot_accepts("set terminal png")) return std::string("png");
  return std::nullopt;
}

// A string quoted for /bin/sh ('...', with ' as '\'').
std::string shell_quote(const std::string& text) {
  std::string q = "'";
  for (char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::optional<std::string> gnuplot_png_terminal() {
  static const std::optional<std::string> terminal = find_terminal();
  return terminal;
}

std::string gnuplot_quote(const std::string& text) {
  std::string q = "'";
  for (char c : text) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

PlotOutcome draw_plots(const std::string& dir, const std::string& script_name,
                       const std::vector<PlotRequest>& plots) {
  const std::filesystem::path d(dir);
  const std::string script_path = (d / script_name).string();
  PlotOutcome out;
  const auto terminal = gnuplot_png_terminal();
  if (!terminal) {
    out.note =
        "plots skipped: gnuplot with a png or pngcairo terminal is not installed (apt-get install "
        "gnuplot-nox)";
    return out;
  }
  std::ostringstream s;
  s << "# gnuplot script written by vedem; redraw from this directory with: gnuplot " << script_name
    << "\n# (it draws to <name>.png.tmp; vedem renames each finished plot to <name>.png)\n";
  for (const PlotRequest& p : plots) {
    s << "reset\n"
      << "set terminal " << *terminal << " size 900,650"
      << (*terminal == "pngcairo" ? " enhanced font 'sans,11'" : "") << "\n"
      << "set output " << gnuplot_quote(p.file + ".tmp") << "\n"
      << "set grid\nset key top left box opaque\nset datafile separator ','\n"
      << p.script << "\n"
      << "unset output\n";
  }
  try {
    io::write_file_atomic(script_path, s.str());
  } catch (const std::exception& e) {
    out.note = std::string("plots skipped: ") + e.what();
    return out;
  }
  const std::string log = script_path + ".log";
  const std::string cmd = "cd " + shell_quote(dir) + " && gnuplot " + shell_quote(script_name) +
                          " >" + shell_quote(script_name + ".log") + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::error_code ec;
  std::string failed;
  for (const PlotRequest& p : plots) {
    const std::string target = (d / p.file).string();
    const std::string tmp = target + ".tmp";
    if (rc == 0 && std::filesystem::exists(tmp) && std::filesystem::file_size(tmp, ec) > 0) {
      std::filesystem::rename(tmp, target, ec);
      if (!ec) {
        out.files.push_back(target);
        continue;
      }
    }
    std::filesystem::remove(tmp, ec);
    failed += (failed.empty() ? "" : ", ") + std::filesystem::path(p.file).filename().string();
  }
  if (failed.empty()) {
    std::filesystem::remove(log, ec);
    out.note = std::to_string(out.files.size()) + " plots drawn with gnuplot (" + *terminal + ")";
  } else {
    out.note = "gnuplot failed for " + failed + " (exit status " + std::to_string(rc) + "; see " +
               log + ")";
    out.files.push_back(log);
  }
  out.files.push_back(script_path);  // listed, so that --overwrite removes it too
  return out;
}

}  // namespace vedem
