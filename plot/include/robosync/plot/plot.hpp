#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace robosync::plot {

/// One curve: y against x.
struct Series {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
  std::string style = "lines";  ///< a gnuplot style: lines, points, linespoints, steps, ...
};

/// One panel of a figure.
struct Panel {
  std::string title;
  std::string xlabel;
  std::string ylabel;
  bool log_x = false;
  bool log_y = false;
  std::vector<Series> series;
  bool equal_axes = false;  ///< one metre is as long on x as on y (drawings of an arm in its plane)
};

/// Renders panels in a grid of `columns` (row by row) into one PNG of width_px with gnuplot
/// (Debian's gnuplot-nox, pngcairo terminal). The data goes inline into the script, which is kept
/// next to the PNG (`<name>.gp`) so a figure can be restyled and re-rendered by hand.
/// Throws std::runtime_error saying what to install when gnuplot is missing, or what failed.
void write_png(const std::vector<Panel>& panels, const std::filesystem::path& png, int columns = 1,
               int width_px = 900, int panel_height_px = 420);

/// True when a gnuplot that can write PNG is on PATH.
[[nodiscard]] bool gnuplot_available();

}  // namespace robosync::plot
