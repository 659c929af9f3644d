// A small rate–distortion plot as SVG, drawn by mocapz itself (no plotting dependency):
// one polyline per series, linear axes with ticks, a legend.
#pragma once
#include <string>
#include <vector>

namespace mocapz::pipeline {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;  // sorted by x when drawn
};

std::string svg_plot(const std::string& title, const std::string& x_label, const std::string& y_label,
                     const std::vector<PlotSeries>& series);

}  // namespace mocapz::pipeline
