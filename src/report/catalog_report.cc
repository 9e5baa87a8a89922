#include "report/catalog_report.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "geometry/angles.h"
#include "report/table.h"
#include "util/files.h"

namespace evalrun {
namespace {

struct Stats {
  double mean = 0, median = 0, p95 = 0, min = 0, max = 0;
};

Stats Summarise(std::vector<double> values) {
  Stats s;
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  double sum = 0;
  for (double v : values) sum += v;
  s.mean = sum / values.size();
  const size_t n = values.size();
  s.median = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  s.p95 = values[std::min(n - 1, static_cast<size_t>(std::ceil(0.95 * n)) - 1)];
  s.min = values.front();
  s.max = values.back();
  return s;
}

// "occlusion.fraction=0.2501;kinect_noise.dropped=0.013": what a view's perturbations achieved.
std::string PerturbationText(const std::map<std::string, double>& values) {
  std::string text;
  for (const auto& [key, value] : values)
    text += fmt::format("{}{}={:.6g}", text.empty() ? "" : ";", key, value);
  return text;
}

struct ObjectViewStats {
  size_t views = 0, empty_views = 0;
  Stats pixels, points, render_ms, backproject_ms;
};

std::map<std::string, ObjectViewStats> PerObject(const CatalogRunResult& result) {
  std::map<std::string, std::vector<const ViewRecord*>> by_object;
  for (const auto& v : result.views) by_object[v.object].push_back(&v);
  std::map<std::string, ObjectViewStats> out;
  for (const auto& [id, views] : by_object) {
    std::vector<double> pixels, points, render, backproject;
    ObjectViewStats& s = out[id];
    for (const ViewRecord* v : views) {
      pixels.push_back(static_cast<double>(v->mask_pixels));
      points.push_back(static_cast<double>(v->points));
      render.push_back(v->t_render_ms);
      backproject.push_back(v->t_backproject_ms);
      if (v->mask_pixels == 0) ++s.empty_views;
    }
    s.views = views.size();
    s.pixels = Summarise(pixels);
    s.points = Summarise(points);
    s.render_ms = Summarise(render);
    s.backproject_ms = Summarise(backproject);
  }
  return out;
}

Table SummaryTable(const CatalogRunResult& result) {
  const auto stats = PerObject(result);
  Table table;
  table.header = {"object", "triangles",   "size (mm)",  "symmetry",           "views",
                  "empty",  "mean pixels", "min pixels", "render ms (median)", "render ms (p95)"};
  table.right_align = {false, true, false, false, true, true, true, true, true, true};
  for (const ObjectRecord& o : result.objects) {
    const auto it = stats.find(o.id);
    const ObjectViewStats s = it == stats.end() ? ObjectViewStats{} : it->second;
    const std::string triangles =
        o.point_cloud ? fmt::format("{} pts", o.vertices) : std::to_string(o.triangles);
    table.AddRow({o.id, triangles,
                  fmt::format("{:.0f}x{:.0f}x{:.0f}", o.extent.x() * 1000, o.extent.y() * 1000,
                              o.extent.z() * 1000),
                  o.symmetry, std::to_string(s.views), std::to_string(s.empty_views),
                  fmt::format("{:.0f}", s.pixels.mean), fmt::format("{:.0f}", s.pixels.min),
                  fmt::format("{:.2f}", s.render_ms.median),
                  fmt::format("{:.2f}", s.render_ms.p95)});
  }
  return table;
}

}  // namespace

std::string CatalogSummaryMarkdown(const CatalogRunResult& result) {
  std::vector<double> render;
  for (const auto& v : result.views) render.push_back(v.t_render_ms + v.t_backproject_ms);
  const Stats all = Summarise(render);
  return ToMarkdown(SummaryTable(result)) +
         fmt::format(
             "\n{} views of {} objects in {:.1f} s on {} threads ({:.0f} views/s); "
             "render + back-project {:.2f} ms median, {:.2f} ms p95 per view\n",
             result.views.size(), result.objects.size(), result.wall_seconds, result.threads,
             result.views.size() / std::max(result.wall_seconds, 1e-9), all.median, all.p95);
}

void WriteCatalogReport(const Experiment& experiment, const RunContext& context,
                        const CatalogRunResult& result, const std::string& folder) {
  Table views;
  views.header = {"object",        "view_set",        "view",         "azimuth_deg",
                  "elevation_deg", "roll_deg",        "distance_mm",  "mask_pixels",
                  "points",        "depth_min_mm",    "depth_max_mm", "mean_r",
                  "mean_g",        "mean_b",          "perturbation", "t_render_ms",
                  "t_perturb_ms",  "t_backproject_ms"};
  for (const ViewRecord& v : result.views) {
    views.AddRow(
        {v.object, v.view_set, std::to_string(v.view),
         fmt::format("{:.3f}", RadToDeg(v.view_point.azimuth)),
         fmt::format("{:.3f}", RadToDeg(v.view_point.elevation)),
         fmt::format("{:.3f}", RadToDeg(v.view_point.roll)),
         fmt::format("{:.1f}", v.view_point.distance * 1000), std::to_string(v.mask_pixels),
         std::to_string(v.points), fmt::format("{:.1f}", v.depth_min * 1000),
         fmt::format("{:.1f}", v.depth_max * 1000), fmt::format("{:.1f}", v.mean_rgb[0]),
         fmt::format("{:.1f}", v.mean_rgb[1]), fmt::format("{:.1f}", v.mean_rgb[2]),
         PerturbationText(v.perturbation), fmt::format("{:.3f}", v.t_render_ms),
         fmt::format("{:.3f}", v.t_perturb_ms), fmt::format("{:.3f}", v.t_backproject_ms)});
  }

  const auto stats = PerObject(result);
  nlohmann::json catalog;
  catalog["experiment"] = experiment.options.name;
  catalog["threads"] = result.threads;
  catalog["wall_seconds"] = result.wall_seconds;
  catalog["objects"] = nlohmann::json::array();
  for (const ObjectRecord& o : result.objects) {
    const auto it = stats.find(o.id);
    const ObjectViewStats s = it == stats.end() ? ObjectViewStats{} : it->second;
    auto stat = [](const Stats& st) {
      return nlohmann::json{{"mean", st.mean},
                            {"median", st.median},
                            {"p95", st.p95},
                            {"min", st.min},
                            {"max", st.max}};
    };
    catalog["objects"].push_back(
        {{"id", o.id},
         {"source", o.source},
         {"symmetry", o.symmetry},
         {"vertices", o.vertices},
         {"triangles", o.triangles},
         {"textured", o.textured},
         {"point_cloud", o.point_cloud},
         {"size_mm", {o.extent.x() * 1000, o.extent.y() * 1000, o.extent.z() * 1000}},
         {"views", s.views},
         {"empty_views", s.empty_views},
         {"mask_pixels", stat(s.pixels)},
         {"points", stat(s.points)},
         {"t_render_ms", stat(s.render_ms)},
         {"t_backproject_ms", stat(s.backproject_ms)}});
  }
  // The manifest goes last: its presence says the other files are complete.
  WriteFileAtomic(folder + "/views.csv", ToCsv(views));
  WriteFileAtomic(folder + "/catalog.json", catalog.dump(2) + "\n");
  WriteFileAtomic(folder + "/catalog.md",
                  "# " + experiment.options.name + "\n\n" + CatalogSummaryMarkdown(result));
  WriteFileAtomic(folder + "/manifest.json", MakeManifest(experiment, context).dump(2) + "\n");
}

}  // namespace evalrun
