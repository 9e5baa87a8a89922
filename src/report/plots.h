#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace evalrun {

// For each sweep axis whose values are all numbers, writes
// <folder>/<metric>_vs_<axis>.svg for recognition_rate, pose_success_rate, rot_err_deg (median)
// and trans_err_mm (median); <axis> is the key's last path component (the full key if two axes
// share it). Hand-written SVG, no plotting dependency: framed axes with ticks and labels, one
// polyline with markers per descriptor and combination of the other axes' values (named in the
// legend; colour = descriptor, dash and marker shape = the other axes' combination), each
// point with a capped error bar of its interval (summary.json's *_ci) when it has one, NaN
// points left out. Files are written atomically. Returns the paths written, in the order written; a
// summary without a numeric axis writes nothing and returns an empty list.
std::vector<std::string> WritePlots(const nlohmann::json& summary, const std::string& folder);

// One line of a LinePlot: its legend name, colour (index into the palette) and style (dash and
// marker shape), its points (x, y) in data units, finite only, and per point its interval
// (low, high) as an error bar, NaN without one (or no bars at all).
struct PlotSeries {
  std::string name;
  size_t colour = 0, style = 0;
  std::vector<std::pair<double, double>> points;
  std::vector<std::pair<double, double>> bars;
};

// A line plot: `percent` puts y on a fixed 0-100 scale, else from 0 to a round number above the
// data.
struct LinePlot {
  std::string title, x_label, y_label;
  bool percent = false;
  double x_min = 0, x_max = -1;  // the x axis' range; empty (min > max): the data's
  std::vector<PlotSeries> series;
};

// The SVG of `plot` in the style of every evalrun plot (framed axes, ticks, legend to the right).
std::string LinePlotSvg(const LinePlot& plot);

// One plot of a summary: a metric against a numeric sweep axis, and its file name.
struct PlotSpec {
  std::string metric, axis_key, file;
};

// The plots WritePlots writes, in its order.
std::vector<PlotSpec> SummaryPlots(const nlohmann::json& summary);

// The SVG text of one plot (what WritePlots writes), for `metric` (see ParseMetric) against the
// sweep axis with this key. Throws InputError unless the axis exists and is numeric.
std::string PlotSvg(const nlohmann::json& summary, const std::string& metric,
                    const std::string& axis_key);

}  // namespace evalrun
