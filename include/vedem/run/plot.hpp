// vedem::plot: PNG plots through gnuplot (the gnuplot-nox package), for `vedem fit` and
// `vedem simulate`. The script is written next to the plots (DIR/<name>.gp, kept so a plot can be
// redrawn or restyled), gnuplot draws every plot to "<file>.tmp", and each finished image is
// renamed over its target: a plot file is either complete or absent. Without gnuplot the plots are
// skipped with a one-line note (never an error).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace vedem {

// "pngcairo" when the installed gnuplot has it, else "png", nullopt without gnuplot (or neither).
// Looked up once per process.
std::optional<std::string> gnuplot_png_terminal();

struct PlotRequest {
  std::string file;    // the PNG to produce: a file name inside the output directory
  std::string script;  // gnuplot commands after "set output": labels, ranges and the plot command
                       // (data files named relative to the output directory)
};

struct PlotOutcome {
  std::vector<std::string> files;  // PNGs produced, then the script (and its log on failure)
  std::string note;                // one line: what was done or why nothing was
};

// Draws every plot with one gnuplot run in `dir`; dir/script_name receives the whole script. Never
// throws for a missing or failing gnuplot (the note says what happened).
PlotOutcome draw_plots(const std::string& dir, const std::string& script_name,
                       const std::vector<PlotRequest>& plots);

// A string quoted for a gnuplot script ('...', with ' doubled).
std::string gnuplot_quote(const std::string& text);

}  // namespace vedem
