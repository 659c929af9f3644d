#include "svg_plot.hpp"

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

// One axis: its range and ticks, linear (1, 2 or 5 × a power of ten, about 6 ticks, from 0)
// or logarithmic (1, 2, 5 per decade, whole decades around the data).
struct Axis {
  bool log = false;
  double lo = 0, hi = 1;
  std::vector<double> ticks;

  Axis(bool logarithmic, double data_lo, double data_hi) : log(logarithmic) {
    if (log) {
      lo = std::pow(10.0, std::floor(std::log10(data_lo)));
      hi = std::pow(10.0, std::ceil(std::log10(data_hi)));
      if (hi <= lo) hi = lo * 10;
      // 1, 2, 5 per decade when there are few decades, else the decades alone.
      const bool dense = hi / lo <= 1e3 * 1.001;
      for (double decade = lo; decade < hi * 1.001; decade *= 10)
        for (double m : {1.0, 2.0, 5.0})
          if (decade * m <= hi * 1.001 && (dense || m == 1.0)) ticks.push_back(decade * m);
    } else {
      const double span = std::max(data_hi, 1e-9);
      const double raw = span / 6, p = std::pow(10.0, std::floor(std::log10(raw)));
      double step = 10 * p;
      for (double m : {1.0, 2.0, 5.0, 10.0})
        if (raw <= m * p) {
          step = m * p;
          break;
        }
      lo = 0;
      hi = std::ceil(span / step) * step;
      for (double t = 0; t <= hi + step / 2; t += step) ticks.push_back(t);
    }
  }
  // 0 at lo, 1 at hi.
  double unit(double v) const { return log ? std::log10(v / lo) / std::log10(hi / lo) : (v - lo) / (hi - lo); }
};
}  // namespace

std::string svg_plot(const PlotAxes& axes, const std::vector<PlotSeries>& series, const std::vector<PlotLine>& lines) {
  const double W = 820, H = 500, left = 70, right = 290, top = 40, bottom = 60;
  double x_lo = 1e300, x_hi = 0, y_lo = 1e300, y_hi = 0;
  auto take = [](double v, bool log, double& lo, double& hi) {
    if (log && !(v > 0)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  };
  for (const PlotSeries& s : series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      take(s.x[i], axes.log_x, x_lo, x_hi);
      take(s.y[i], axes.log_y, y_lo, y_hi);
    }
  for (const PlotLine& l : lines) take(l.y, axes.log_y, y_lo, y_hi);
  if (x_hi <= 0) x_lo = 0.1, x_hi = 1;
  if (y_hi <= 0) y_lo = 0.1, y_hi = 1;
  const Axis ax(axes.log_x, x_lo, x_hi), ay(axes.log_y, y_lo, y_hi);
  auto px = [&](double x) { return left + ax.unit(x) * (W - left - right); };
  auto py = [&](double y) { return H - bottom - ay.unit(y) * (H - top - bottom); };
  static const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(W) + "\" height=\"" + num(H) +
                    "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg += "<text x=\"" + num((left + W - right) / 2) + "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">" + escape(axes.title) +
         "</text>\n";
  for (double x : ax.ticks)
    svg += "<line x1=\"" + num(px(x)) + "\" y1=\"" + num(top) + "\" x2=\"" + num(px(x)) + "\" y2=\"" + num(H - bottom) +
           "\" stroke=\"#ddd\"/>\n<text x=\"" + num(px(x)) + "\" y=\"" + num(H - bottom + 16) + "\" text-anchor=\"middle\">" +
           num(x) + "</text>\n";
  for (double y : ay.ticks)
    svg += "<line x1=\"" + num(left) + "\" y1=\"" + num(py(y)) + "\" x2=\"" + num(W - right) + "\" y2=\"" + num(py(y)) +
           "\" stroke=\"#ddd\"/>\n<text x=\"" + num(left - 6) + "\" y=\"" + num(py(y) + 4) + "\" text-anchor=\"end\">" + num(y) +
           "</text>\n";
  svg += "<rect x=\"" + num(left) + "\" y=\"" + num(top) + "\" width=\"" + num(W - left - right) + "\" height=\"" +
         num(H - top - bottom) + "\" fill=\"none\" stroke=\"black\"/>\n";
  svg += "<text x=\"" + num((left + W - right) / 2) + "\" y=\"" + num(H - 18) + "\" text-anchor=\"middle\">" +
         escape(axes.x_label) + "</text>\n";
  svg += "<text transform=\"translate(18," + num((top + H - bottom) / 2) + ") rotate(-90)\" text-anchor=\"middle\">" +
         escape(axes.y_label) + "</text>\n";
  std::size_t legend = 0;
  auto legend_entry = [&](const std::string& label, const std::string& colour, bool dashed) {
    const double ly = top + 14 + 18 * static_cast<double>(legend++);
    svg += "<line x1=\"" + num(W - right + 12) + "\" y1=\"" + num(ly - 4) + "\" x2=\"" + num(W - right + 32) + "\" y2=\"" +
           num(ly - 4) + "\" stroke=\"" + colour + "\" stroke-width=\"2\"" + (dashed ? " stroke-dasharray=\"5,3\"" : "") +
           "/>\n<text x=\"" + num(W - right + 38) + "\" y=\"" + num(ly) + "\">" + escape(label) + "</text>\n";
  };
  for (std::size_t k = 0; k < series.size(); ++k) {
    const PlotSeries& s = series[k];
    const std::string colour = colours[(s.colour >= 0 ? static_cast<std::size_t>(s.colour) : k) % 8];
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < s.x.size(); ++i)
      if ((!axes.log_x || s.x[i] > 0) && (!axes.log_y || s.y[i] > 0)) order.push_back(i);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.x[a] < s.x[b]; });
    std::string points;
    for (std::size_t i : order) points += num(px(s.x[i])) + "," + num(py(s.y[i])) + " ";
    svg += "<polyline fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"2\"" +
           (s.dashed ? " stroke-dasharray=\"5,3\"" : "") + " points=\"" + points + "\"/>\n";
    for (std::size_t i : order)
      svg += "<circle cx=\"" + num(px(s.x[i])) + "\" cy=\"" + num(py(s.y[i])) + "\" r=\"3.5\" fill=\"" + colour + "\"/>\n";
    legend_entry(s.label, colour, s.dashed);
  }
  // Reference lines: thin, dotted, in greys of their own; named in the legend (close lines
  // would make labels on the plot collide).
  static const char* greys[] = {"#222", "#666", "#999", "#bbb"};
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const PlotLine& l = lines[k];
    if (axes.log_y && !(l.y > 0)) continue;
    const std::string grey = greys[k % 4];
    svg += "<line x1=\"" + num(left) + "\" y1=\"" + num(py(l.y)) + "\" x2=\"" + num(W - right) + "\" y2=\"" + num(py(l.y)) +
           "\" stroke=\"" + grey + "\" stroke-width=\"1.5\" stroke-dasharray=\"2,3\"/>\n";
    const double ly = top + 14 + 18 * static_cast<double>(legend++);
    svg += "<line x1=\"" + num(W - right + 12) + "\" y1=\"" + num(ly - 4) + "\" x2=\"" + num(W - right + 32) + "\" y2=\"" +
           num(ly - 4) + "\" stroke=\"" + grey + "\" stroke-width=\"1.5\" stroke-dasharray=\"2,3\"/>\n<text x=\"" +
           num(W - right + 38) + "\" y=\"" + num(ly) + "\">" + escape(l.label) + "</text>\n";
  }
  return svg + "</svg>\n";
}

}  // namespace mocapz::pipeline
