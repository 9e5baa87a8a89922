#pragma once

#include <string>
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
