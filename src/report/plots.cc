#include "report/plots.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iterator>
#include <limits>

#include <fmt/format.h>

#include "report/summary_tables.h"
#include "report/table.h"
#include "util/error.h"
#include "util/files.h"

namespace evalrun {
namespace {

using nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Tableau 10: distinguishable, and still apart for most colour-blind readers.
constexpr const char* kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                    "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
constexpr const char* kDashes[] = {"", "6,3", "2,3", "8,3,2,3"};
constexpr int kShapes = 4;  // circle, square, triangle, diamond

// Canvas layout in px: the legend sits right of the plot area so it never hides data.
constexpr double kWidth = 760, kLeft = 70, kRight = 560, kTop = 40, kLegendX = 580;
constexpr double kMinHeight = 420, kBottomMargin = 60, kLegendRow = 18;

// 1, 2 or 5 times a power of ten near `rough`: tick steps a reader can add up.
double NiceStep(double rough) {
  const double power = std::pow(10.0, std::floor(std::log10(rough)));
  const double f = rough / power;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * power;
}

std::vector<double> Ticks(double lo, double hi) {
  const double step = NiceStep((hi - lo) / 5);
  std::vector<double> ticks;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; ++k)
    ticks.push_back(k * step + 0.0);  // + 0.0 turns -0 into 0
  return ticks;
}

std::string Marker(int shape, double x, double y, const char* colour) {
  switch (shape % kShapes) {
    case 1:
      return fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"7\" height=\"7\" fill=\"{}\"/>",
                         x - 3.5, y - 3.5, colour);
    case 2:
      return fmt::format(
          "<polygon points=\"{:.1f},{:.1f} {:.1f},{:.1f} {:.1f},{:.1f}\" fill=\"{}\"/>", x, y - 4.5,
          x - 4, y + 3, x + 4, y + 3, colour);
    case 3:
      return fmt::format(
          "<polygon points=\"{:.1f},{:.1f} {:.1f},{:.1f} {:.1f},{:.1f} {:.1f},{:.1f}\" "
          "fill=\"{}\"/>",
          x, y - 4.5, x + 4.5, y, x, y + 4.5, x - 4.5, y, colour);
    default:
      return fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"3.5\" fill=\"{}\"/>", x, y,
                         colour);
  }
}

bool IsNumeric(const json& axis) {
  const json& values = axis.at("values");
  return !values.empty() &&
         std::all_of(values.begin(), values.end(), [](const json& v) { return v.is_number(); });
}

// Each point's confidence interval as a capped vertical bar; `px`, `py` map data to pixels.
template <class ToPixelX, class ToPixelY>
std::string ErrorBarsSvg(const PlotSeries& s, const ToPixelX& px, const ToPixelY& py,
                         const char* colour) {
  std::string out;
  for (size_t p = 0; p < s.bars.size(); ++p) {
    const auto [low, high] = s.bars[p];
    if (!std::isfinite(low) || !std::isfinite(high)) continue;
    const double x = px(s.points[p].first);
    out += fmt::format(
        "<path d=\"M{0:.1f},{1:.1f}V{2:.1f}M{3:.1f},{1:.1f}H{4:.1f}M{3:.1f},{2:.1f}H{4:.1f}\" "
        "stroke=\"{5}\" stroke-opacity=\"0.55\" stroke-width=\"1.2\" fill=\"none\"/>\n",
        x, py(low), py(high), x - 3, x + 3, colour);
  }
  return out;
}

}  // namespace

std::string PlotSvg(const json& summary, const std::string& metric, const std::string& axis_key) {
  CheckSummaryShape(summary, "summary");
  const MetricInfo info = ParseMetric(metric);
  const json* axis = FindSweepAxis(summary, axis_key);
  if (!axis || !IsNumeric(*axis))
    throw InputError("summary: sweep: expected a numeric axis \"" + axis_key + "\", found " +
                     (axis ? "non-numeric values" : "none"));

  // The other axes, each combination of their values giving one line per descriptor.
  json others = json::array();
  std::vector<std::string> other_keys;
  for (const json& a : summary.at("sweep"))
    if (a.at("key") != axis_key) {
      others.push_back(a);
      other_keys.push_back(a.at("key").get<std::string>());
    }
  json others_summary = {{"sweep", others}, {"rows", json::array()}};
  const std::vector<SummaryColumn> combinations = SummaryColumns(others_summary);

  std::vector<double> xs;
  for (const json& v : axis->at("values")) xs.push_back(v.get<double>());
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());

  const std::vector<std::string> descriptors = SummaryDescriptors(summary);
  const SummaryRows rows(summary);
  LinePlot plot;
  std::vector<PlotSeries>& series = plot.series;
  for (size_t d = 0; d < descriptors.size(); ++d)
    for (size_t c = 0; c < combinations.size(); ++c) {
      PlotSeries s;
      s.colour = d;
      s.style = c;
      s.name = descriptors[d] + (other_keys.empty() ? "" : ", " + combinations[c].label);
      for (double x : xs) {
        json condition = combinations[c].condition;
        condition[axis_key] = x;  // a double; it finds an integer 2 as well
        const json* row = rows.Find(descriptors[d], condition);
        const double scale = info.is_rate ? 100.0 : 1.0;
        const double y =
            row ? MetricValue(*row, info) * scale : std::numeric_limits<double>::quiet_NaN();
        if (!std::isfinite(y)) continue;
        s.points.emplace_back(x, y);
        const auto [low, high] = MetricInterval(*row, info);
        s.bars.emplace_back(low * scale, high * scale);  // NaN without an interval
      }
      series.push_back(std::move(s));
    }

  plot.percent = info.is_rate;
  plot.x_min = xs.front();
  plot.x_max = xs.back();
  const std::vector<std::string> keys = SweepKeys(summary);
  const size_t axis_index =
      static_cast<size_t>(std::find(keys.begin(), keys.end(), axis_key) - keys.begin());
  const std::string axis_name = AxisNames(keys)[axis_index];
  const auto name = summary.find("experiment");
  const std::string experiment =
      name != summary.end() && name->is_string() ? name->get<std::string>() : "";
  plot.title = (experiment.empty() ? "" : experiment + ": ") + info.title + " vs " + axis_name;
  plot.x_label = axis_key;
  plot.y_label = info.title;
  return LinePlotSvg(plot);
}

std::string LinePlotSvg(const LinePlot& plot) {
  const std::vector<PlotSeries>& series = plot.series;
  // Data ranges: rates on a fixed 0–100 % so plots compare across runs; errors from 0.
  double x_lo = kInf, x_hi = -kInf;
  for (const PlotSeries& s : series)
    for (const auto& p : s.points) x_lo = std::min(x_lo, p.first), x_hi = std::max(x_hi, p.first);
  if (plot.x_min <= plot.x_max) x_lo = plot.x_min, x_hi = plot.x_max;
  if (x_lo > x_hi) x_lo = x_hi = 0;
  if (x_hi == x_lo) x_lo -= 1, x_hi += 1;
  const double pad = 0.04 * (x_hi - x_lo);  // markers stay off the frame
  x_lo -= pad;
  x_hi += pad;
  double y_lo = 0, y_hi = 100;
  if (!plot.percent) {
    double y_max = 0;
    for (const PlotSeries& s : series) {
      for (const auto& p : s.points) y_max = std::max(y_max, p.second);
      for (const auto& bar : s.bars)
        if (std::isfinite(bar.second)) y_max = std::max(y_max, bar.second);
    }
    if (y_max <= 0) y_max = 1;
    const double step = NiceStep(y_max * 1.05 / 5);
    y_hi = std::ceil(y_max * 1.05 / step) * step;
  }

  const double height = std::max(kMinHeight, kTop + kLegendRow * series.size() + kBottomMargin);
  const double bottom = height - kBottomMargin;
  auto px = [&](double x) { return kLeft + (x - x_lo) / (x_hi - x_lo) * (kRight - kLeft); };
  auto py = [&](double y) { return bottom - (y - y_lo) / (y_hi - y_lo) * (bottom - kTop); };

  std::string out = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:.0f}\" height=\"{1:.0f}\" "
      "viewBox=\"0 0 {0:.0f} {1:.0f}\" font-family=\"sans-serif\" font-size=\"12\">\n"
      "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
      kWidth, height);
  out +=
      fmt::format("<text x=\"{:.1f}\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">{}</text>\n",
                  (kLeft + kRight) / 2, XmlEscape(plot.title));

  // Grid, ticks and tick labels.
  out += "<g stroke=\"#e0e0e0\" stroke-width=\"1\">\n";
  for (double t : Ticks(x_lo, x_hi))
    out += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\"/>\n",
                       px(t), kTop, bottom);
  for (double t : Ticks(y_lo, y_hi))
    out += fmt::format("<line x1=\"{0:.1f}\" y1=\"{2:.1f}\" x2=\"{1:.1f}\" y2=\"{2:.1f}\"/>\n",
                       kLeft, kRight, py(t));
  out += "</g>\n";
  out += fmt::format(
      "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"none\" "
      "stroke=\"black\"/>\n",
      kLeft, kTop, kRight - kLeft, bottom - kTop);
  for (double t : Ticks(x_lo, x_hi))
    out += fmt::format(
        "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"black\"/>"
        "<text x=\"{0:.1f}\" y=\"{3:.1f}\" text-anchor=\"middle\">{4:g}</text>\n",
        px(t), bottom, bottom + 5, bottom + 18, t);
  for (double t : Ticks(y_lo, y_hi))
    out += fmt::format(
        "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" stroke=\"black\"/>"
        "<text x=\"{3:.1f}\" y=\"{4:.1f}\" text-anchor=\"end\">{5:g}</text>\n",
        kLeft - 5, py(t), kLeft, kLeft - 8, py(t) + 4, t);
  out += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n",
                     (kLeft + kRight) / 2, bottom + 40, XmlEscape(plot.x_label));
  out += fmt::format(
      "<text x=\"18\" y=\"{0:.1f}\" text-anchor=\"middle\" transform=\"rotate(-90 18 {0:.1f})\">"
      "{1}</text>\n",
      (kTop + bottom) / 2, XmlEscape(plot.y_label));

  // Lines, markers, legend.
  for (size_t i = 0; i < series.size(); ++i) {
    const PlotSeries& s = series[i];
    const char* colour = kColours[s.colour % std::size(kColours)];
    const char* dash = kDashes[s.style % std::size(kDashes)];
    const int shape = static_cast<int>(s.style % kShapes);
    const std::string dash_attr =
        *dash ? fmt::format(" stroke-dasharray=\"{}\"", dash) : std::string();
    out += ErrorBarsSvg(s, px, py, colour);  // first, under the lines
    if (!s.points.empty()) {
      std::string points;
      for (const auto& [x, y] : s.points)
        points += fmt::format("{}{:.1f},{:.1f}", points.empty() ? "" : " ", px(x), py(y));
      out += fmt::format(
          "<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"2\"{} points=\"{}\"/>\n", colour,
          dash_attr, points);
      for (const auto& [x, y] : s.points) out += Marker(shape, px(x), py(y), colour) + "\n";
    }
    const double ly = kTop + 8 + kLegendRow * i;
    out += fmt::format(
        "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" "
        "stroke-width=\"2\"{}/>",
        kLegendX, ly, kLegendX + 24, ly, colour, dash_attr);
    out += Marker(shape, kLegendX + 12, ly, colour);
    out += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\">{}{}</text>\n", kLegendX + 30, ly + 4,
                       XmlEscape(s.name), s.points.empty() ? " (no data)" : "");
  }
  return out + "</svg>\n";
}

std::vector<PlotSpec> SummaryPlots(const json& summary) {
  CheckSummaryShape(summary, "summary");
  std::vector<PlotSpec> plots;
  const std::vector<std::string> keys = SweepKeys(summary);
  const std::vector<std::string> names = AxisNames(keys);
  std::vector<std::string> metrics = {"recognition_rate", "pose_success_rate", "rot_err_deg",
                                      "trans_err_mm"};
  // Recorded on request only (metrics.truth_distance): the VCSH paper's Fig. 11.
  const json& rows = summary.at("rows");
  if (std::any_of(rows.begin(), rows.end(),
                  [](const json& row) { return row.contains("truth_distance"); }))
    metrics.push_back("truth_distance");
  for (size_t a = 0; a < keys.size(); ++a) {
    if (!IsNumeric(*FindSweepAxis(summary, keys[a]))) continue;
    std::string file_axis = names[a];
    for (char& c : file_axis)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.') c = '_';
    for (const std::string& metric : metrics)
      plots.push_back({metric, keys[a], metric + "_vs_" + file_axis + ".svg"});
  }
  return plots;
}

std::vector<std::string> WritePlots(const json& summary, const std::string& folder) {
  std::vector<std::string> written;
  for (const PlotSpec& plot : SummaryPlots(summary)) {
    const std::string path = (folder.empty() ? "" : folder + "/") + plot.file;
    WriteFileAtomic(path, PlotSvg(summary, plot.metric, plot.axis_key));
    written.push_back(path);
  }
  return written;
}

}  // namespace evalrun
