// A small rate–distortion plot as SVG, drawn by mocapz itself (no plotting dependency):
// one polyline per series, horizontal reference lines (e.g. lossless baselines, which have
// no error to place them by), linear or logarithmic axes with ticks, a legend.
#pragma once
#include <string>
#include <vector>

namespace mocapz::pipeline {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;  // sorted by x when drawn
  bool dashed = false;
  int colour = -1;  // palette index (default: the series' own index)
};

struct PlotLine {  // a horizontal line at y, across the whole plot
  std::string label;
  double y = 0;
};

struct PlotAxes {
  std::string title, x_label, y_label;
  bool log_x = false, log_y = false;  // logarithmic axes take only values > 0
};

std::string svg_plot(const PlotAxes& axes, const std::vector<PlotSeries>& series, const std::vector<PlotLine>& lines = {});

}  // namespace mocapz::pipeline
