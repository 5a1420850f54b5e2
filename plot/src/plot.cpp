#include "robosync/plot/plot.hpp"

#include <fmt/format.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace robosync::plot {

namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

int run_shell(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

bool gnuplot_available() { return run_shell("gnuplot -e 'set terminal pngcairo' >/dev/null 2>&1") == 0; }

void write_png(const std::vector<Panel>& panels, const std::filesystem::path& png, int columns, int width_px,
               int panel_height_px) {
  if (panels.empty()) throw std::invalid_argument("write_png: no panels for " + png.string());
  if (!gnuplot_available()) {
    throw std::runtime_error("cannot write " + png.string() +
                             ": gnuplot with PNG output is missing (install Debian's gnuplot-nox; scripts/setup.sh does)");
  }
  const int cols = std::max(1, columns);
  const int rows = static_cast<int>((panels.size() + static_cast<std::size_t>(cols) - 1) / static_cast<std::size_t>(cols));
  std::filesystem::path script = png;
  script.replace_extension(".gp");

  std::string gp;
  // Data blocks first: a gnuplot datablock per series, NaN rows skipped so gaps are honest.
  for (std::size_t p = 0; p < panels.size(); ++p) {
    for (std::size_t s = 0; s < panels[p].series.size(); ++s) {
      const auto& ser = panels[p].series[s];
      if (ser.x.size() != ser.y.size()) throw std::invalid_argument("write_png: series '" + ser.label + "' has x and y of different lengths");
      gp += fmt::format("$d{}_{} << EOD\n", p, s);
      for (std::size_t i = 0; i < ser.x.size(); ++i) {
        if (std::isfinite(ser.x[i]) && std::isfinite(ser.y[i])) gp += fmt::format("{:.10g} {:.10g}\n", ser.x[i], ser.y[i]);
      }
      gp += "EOD\n";
    }
  }
  gp += fmt::format("set terminal pngcairo size {},{} enhanced font 'DejaVu Sans,10'\n", width_px, panel_height_px * rows);
  gp += fmt::format("set output {}\n", quoted(png.string()));
  gp += fmt::format("set multiplot layout {},{}\n", rows, cols);
  gp += "set grid\nset key top right\n";
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const auto& pan = panels[p];
    gp += fmt::format("set title {}\nset xlabel {}\nset ylabel {}\n", quoted(pan.title), quoted(pan.xlabel), quoted(pan.ylabel));
    gp += pan.log_x ? "set logscale x\nset format x \"10^{%L}\"\n" : "unset logscale x\nset format x \"% g\"\n";
    gp += pan.log_y ? "set logscale y\nset format y \"10^{%L}\"\n" : "unset logscale y\nset format y \"% g\"\n";
    gp += pan.equal_axes ? "set size ratio -1\n" : "set size noratio\n";
    gp += "plot ";
    for (std::size_t s = 0; s < pan.series.size(); ++s) {
      gp += fmt::format("{}$d{}_{} using 1:2 with {} title {}", s == 0 ? "" : ", ", p, s, pan.series[s].style,
                        quoted(pan.series[s].label));
    }
    gp += pan.series.empty() ? "NaN notitle\n" : "\n";
  }
  gp += "unset multiplot\n";

  std::filesystem::create_directories(png.parent_path().empty() ? "." : png.parent_path());
  {
    std::ofstream out(script);
    out << gp;
    if (!out) throw std::runtime_error("cannot write " + script.string());
  }
  const std::string log = script.string() + ".log";
  if (run_shell("gnuplot " + quoted(script.string()) + " >" + quoted(log) + " 2>&1") != 0) {
    throw std::runtime_error("gnuplot failed on " + script.string() + " (see " + log + ")");
  }
  std::filesystem::remove(log);
}

}  // namespace robosync::plot
