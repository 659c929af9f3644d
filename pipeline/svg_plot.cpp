#include "pipeline/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace mocapz::pipeline {
namespace {
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}
std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
  return out;
}
// A "nice" tick step for a range (1, 2 or 5 × a power of ten, about 6 ticks).
double tick_step(double span) {
  const double raw = span / 6, p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * p) return m * p;
  return 10 * p;
}
}  // namespace

std::string svg_plot(const std::string& title, const std::string& x_label, const std::string& y_label,
                     const std::vector<PlotSeries>& series) {
  const double W = 760, H = 480, left = 70, right = 220, top = 40, bottom = 60;
  double x0 = 0, x1 = 1e-9, y0 = 0, y1 = 1e-9;
  for (const PlotSeries& s : series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      x1 = std::max(x1, s.x[i]);
      y1 = std::max(y1, s.y[i]);
    }
  const double xs = tick_step(x1 - x0), ys = tick_step(y1 - y0);
  x1 = std::ceil(x1 / xs) * xs;
  y1 = std::ceil(y1 / ys) * ys;
  auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * (W - left - right); };
  auto py = [&](double y) { return H - bottom - (y - y0) / (y1 - y0) * (H - top - bottom); };
  static const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(W) + "\" height=\"" + num(H) +
                    "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg += "<text x=\"" + num(W / 2 - right / 2) + "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">" + escape(title) + "</text>\n";
  for (double x = x0; x <= x1 + xs / 2; x += xs) {
    svg += "<line x1=\"" + num(px(x)) + "\" y1=\"" + num(top) + "\" x2=\"" + num(px(x)) + "\" y2=\"" + num(H - bottom) +
           "\" stroke=\"#ddd\"/>\n<text x=\"" + num(px(x)) + "\" y=\"" + num(H - bottom + 16) + "\" text-anchor=\"middle\">" +
           num(x) + "</text>\n";
  }
  for (double y = y0; y <= y1 + ys / 2; y += ys) {
    svg += "<line x1=\"" + num(left) + "\" y1=\"" + num(py(y)) + "\" x2=\"" + num(W - right) + "\" y2=\"" + num(py(y)) +
           "\" stroke=\"#ddd\"/>\n<text x=\"" + num(left - 6) + "\" y=\"" + num(py(y) + 4) + "\" text-anchor=\"end\">" + num(y) +
           "</text>\n";
  }
  svg += "<rect x=\"" + num(left) + "\" y=\"" + num(top) + "\" width=\"" + num(W - left - right) + "\" height=\"" +
         num(H - top - bottom) + "\" fill=\"none\" stroke=\"black\"/>\n";
  svg += "<text x=\"" + num((left + W - right) / 2) + "\" y=\"" + num(H - 18) + "\" text-anchor=\"middle\">" + escape(x_label) + "</text>\n";
  svg += "<text transform=\"translate(18," + num((top + H - bottom) / 2) + ") rotate(-90)\" text-anchor=\"middle\">" +
         escape(y_label) + "</text>\n";
  for (std::size_t k = 0; k < series.size(); ++k) {
    const PlotSeries& s = series[k];
    const char* colour = colours[k % 8];
    std::vector<std::size_t> order(s.x.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.x[a] < s.x[b]; });
    std::string points;
    for (std::size_t i : order) points += num(px(s.x[i])) + "," + num(py(s.y[i])) + " ";
    svg += "<polyline fill=\"none\" stroke=\"" + std::string(colour) + "\" stroke-width=\"2\" points=\"" + points + "\"/>\n";
    for (std::size_t i : order)
      svg += "<circle cx=\"" + num(px(s.x[i])) + "\" cy=\"" + num(py(s.y[i])) + "\" r=\"3.5\" fill=\"" + colour + "\"/>\n";
    const double ly = top + 14 + 18 * static_cast<double>(k);
    svg += "<line x1=\"" + num(W - right + 12) + "\" y1=\"" + num(ly - 4) + "\" x2=\"" + num(W - right + 32) + "\" y2=\"" +
           num(ly - 4) + "\" stroke=\"" + colour + "\" stroke-width=\"2\"/>\n<text x=\"" + num(W - right + 38) + "\" y=\"" +
           num(ly) + "\">" + escape(s.label) + "</text>\n";
  }
  return svg + "</svg>\n";
}

}  // namespace mocapz::pipeline
