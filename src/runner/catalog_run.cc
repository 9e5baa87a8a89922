#include "runner/catalog_run.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>
#include <string_view>

#include <fmt/format.h>

#include "preprocess/backproject.h"
#include "preprocess/view_io.h"
#include "render/renderer.h"
#include "util/files.h"
#include "util/log.h"
#include "util/parallel.h"
#include "util/random.h"
#include "util/timer.h"

namespace evalrun {
namespace {

struct Job {
  size_t object_index;
  const char* view_set;
  int view;
  ViewPoint view_point;
};

void Measure(const RenderedView& view, const Cloud& cloud, ViewRecord* record) {
  record->mask_pixels = view.CountMaskPixels();
  record->points = cloud.valid_count;
  double sum[3] = {0, 0, 0};
  double depth_min = 0, depth_max = 0;
  size_t covered = 0, with_depth = 0;
  for (int y = view.y_begin; y < view.y_end; ++y) {
    for (int x = view.x_begin; x < view.x_end; ++x) {
      const size_t i = static_cast<size_t>(y) * view.width() + x;
      if (!view.mask[i]) continue;
      ++covered;
      for (int c = 0; c < 3; ++c) sum[c] += view.rgb[3 * i + c];
      const double z = view.depth[i];
      if (!(z > 0)) continue;  // dropout leaves object pixels without depth
      depth_min = with_depth == 0 ? z : std::min(depth_min, z);
      depth_max = with_depth == 0 ? z : std::max(depth_max, z);
      ++with_depth;
    }
  }
  record->depth_min = depth_min;
  record->depth_max = depth_max;
  for (int c = 0; c < 3; ++c) record->mean_rgb[c] = covered ? sum[c] / covered : 0.0;
}

}  // namespace

CatalogRunResult RunCatalog(const Experiment& experiment, const Catalog& catalog,
                            const CatalogRunSettings& settings) {
  const ExperimentOptions& options = experiment.options;
  CatalogRunResult result;
  std::vector<Job> jobs;
  for (size_t o = 0; o < catalog.objects.size(); ++o) {
    const ObjectModel& object = catalog.objects[o];
    ObjectRecord record;
    record.id = object.id;
    record.source = object.source;
    record.symmetry = ToString(object.symmetry.kind);
    record.vertices = object.mesh.vertex_count();
    record.triangles = object.mesh.triangle_count();
    record.textured = object.mesh.texture != nullptr && !object.mesh.uvs.empty();
    record.point_cloud = object.mesh.is_point_cloud;
    record.extent = object.mesh.Bounds().sizes().cast<double>();
    result.objects.push_back(record);
    for (const auto& [set_name, set] :
         {std::pair<const char*, const ViewSetOptions*>{"train", &options.train},
          std::pair<const char*, const ViewSetOptions*>{"test", &options.test}}) {
      Rng rng = MakeRng(options.seed, {"views", set_name, object.id});
      const std::vector<ViewPoint> views = set->Generate(rng);
      for (size_t v = 0; v < views.size(); ++v)
        jobs.push_back({o, set_name, static_cast<int>(v), views[v]});
    }
  }

  result.views.resize(jobs.size());
  result.threads = ResolveThreadCount(settings.threads);
  std::atomic<size_t> next{0}, done{0};
  Timer wall;
  Timer last_report;
  std::mutex report_mutex;
  // One renderer per worker, created and destroyed on the worker's own thread (GL contexts are
  // bound to the thread that made them current).
  ParallelFor(static_cast<size_t>(result.threads), result.threads, [&](size_t, int) {
    std::unique_ptr<Renderer> renderer = CreateOsmesaRenderer(options.camera, options.render);
    RenderedView clean, perturbed;
    Cloud cloud;
    for (size_t j = next.fetch_add(1); j < jobs.size(); j = next.fetch_add(1)) {
      const Job& job = jobs[j];
      const ObjectModel& object = catalog.objects[job.object_index];
      ViewRecord& record = result.views[j];
      record.object = object.id;
      record.view_set = job.view_set;
      record.view = job.view;
      record.view_point = job.view_point;
      const bool is_test = std::string_view(job.view_set) == "test";
      const std::string view_name = std::to_string(job.view);
      RenderSetup setup{CamFromModelForView(job.view_point), options.lighting};
      PerturbationRecord perturbation;
      Timer timer;
      if (is_test) {
        // Separate streams before and after rendering: skipping one never shifts the other.
        Rng rng = MakeRng(options.seed, {"perturb-before", object.id, view_name});
        experiment.perturb->BeforeRender(&setup, &perturbation, rng);
      }
      renderer->Render(object, setup.cam_from_model, setup.lighting, &clean);
      clean.object_id = object.id;
      record.t_render_ms = timer.ElapsedMs();
      const RenderedView* view = &clean;
      if (is_test && !experiment.perturb->empty()) {
        timer.Restart();
        Rng rng = MakeRng(options.seed, {"perturb-after", object.id, view_name});
        // A copy: the renderer clears only what it drew last, and noise reaches the background.
        experiment.perturb->Apply(clean, &perturbed, &perturbation, rng);
        record.t_perturb_ms = timer.ElapsedMs();
        view = &perturbed;
      }
      record.perturbation = perturbation.values;
      timer.Restart();
      BackProject(*view, &cloud);
      record.t_backproject_ms = timer.ElapsedMs();
      Measure(*view, cloud, &record);
      if (!settings.views_folder.empty()) {
        WriteViewFiles(*view, setup.lighting,
                       PathInside(settings.views_folder,
                                  fmt::format("{}/{}_{:04d}", object.id, job.view_set, job.view)));
      }
      const size_t finished = done.fetch_add(1) + 1;
      if (settings.progress) {
        std::lock_guard<std::mutex> lock(report_mutex);
        if (last_report.ElapsedSeconds() >= 2.0 || finished == jobs.size()) {
          last_report.Restart();
          const double rate = finished / std::max(1e-9, wall.ElapsedSeconds());
          Log(LogLevel::kInfo, "rendered {}/{} views ({:.0f} views/s, ETA {:.0f} s)", finished,
              jobs.size(), rate, (jobs.size() - finished) / std::max(rate, 1e-9));
        }
      }
    }
  });
  result.wall_seconds = wall.ElapsedSeconds();
  return result;
}

}  // namespace evalrun
