#include "runner/training.h"

#include <atomic>
#include <filesystem>
#include <optional>

#include <fmt/format.h>

#include "config/fields.h"
#include "preprocess/backproject.h"
#include "preprocess/pipeline.h"
#include "render/renderer.h"
#include "runner/progress.h"
#include "runner/surface.h"
#include "util/build_info.h"
#include "util/error.h"
#include "util/hash.h"
#include "util/log.h"
#include "util/parallel.h"
#include "util/random.h"
#include "util/timer.h"

namespace evalrun {
namespace {

// Bump when what a cache file holds, or how training computes it, changes.
constexpr int kTrainingFormat = 3;  // 3: fitted descriptor options in the metadata

nlohmann::json PoseToJson(const Pose& pose) { return pose.ToRowMajor(); }

Pose PoseFromJson(const nlohmann::json& j) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = j.at(4 * r + c).get<double>();
  return Pose::FromMatrix(m);
}

// The per-view pose data, stored as the database's metadata: what the cache must give back.
std::string MetadataOf(const TrainedDescriptor& trained) {
  nlohmann::json views = nlohmann::json::array();
  for (size_t o = 0; o < trained.views.size(); ++o) {
    for (size_t v = 0; v < trained.views[o].size(); ++v) {
      const TrainingView& view = trained.views[o][v];
      nlohmann::json frames = nlohmann::json::array();
      for (const Pose& frame : view.frames) frames.push_back(PoseToJson(frame));
      std::vector<int> valid(view.frame_valid.begin(), view.frame_valid.end());
      views.push_back({PoseToJson(view.cam_from_model),
                       {view.centroid_cam.x(), view.centroid_cam.y(), view.centroid_cam.z()},
                       frames,
                       valid});
    }
  }
  std::vector<size_t> counts;
  for (const auto& object_views : trained.views) counts.push_back(object_views.size());
  nlohmann::json fitted;  // null unless Fit learned something
  if (trained.fitted) fitted = trained.descriptor->options();
  return nlohmann::json{{"key", trained.key},
                        {"fitted_options", fitted},
                        {"train_views", trained.info.views},
                        {"failed_views", trained.info.failed_views},
                        {"seconds", trained.info.seconds},
                        {"views_per_object", counts},
                        {"views", views}}
      .dump();
}

// Reads a cache file back; nullopt (and a warning) when it is unusable, so it is rebuilt.
std::optional<TrainedDescriptor> LoadCached(const std::string& path, const std::string& key,
                                            const std::shared_ptr<const Descriptor>& configured) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  try {
    TrainedDescriptor trained;
    trained.key = key;
    auto database = std::make_shared<Database>(Database::Load(path));
    const nlohmann::json meta = nlohmann::json::parse(database->metadata());
    if (meta.at("key").get<std::string>() != key)
      throw InputError(path + ": key: expected " + key + ", found another");
    const auto counts = meta.at("views_per_object").get<std::vector<size_t>>();
    const nlohmann::json& views = meta.at("views");
    size_t next = 0;
    trained.views.resize(counts.size());
    for (size_t o = 0; o < counts.size(); ++o) {
      trained.views[o].resize(counts[o]);
      for (size_t v = 0; v < counts[o]; ++v) {
        const nlohmann::json& j = views.at(next++);
        TrainingView& view = trained.views[o][v];
        view.cam_from_model = PoseFromJson(j.at(0));
        view.centroid_cam = Eigen::Vector3f(j.at(1).at(0).get<float>(), j.at(1).at(1).get<float>(),
                                            j.at(1).at(2).get<float>());
        for (const auto& frame : j.at(2)) view.frames.push_back(PoseFromJson(frame));
        for (const auto& valid : j.at(3)) view.frame_valid.push_back(valid.get<int>() != 0);
      }
    }
    const nlohmann::json& fitted = meta.at("fitted_options");
    trained.fitted = !fitted.is_null();
    trained.descriptor =
        fitted.is_null() ? configured : std::shared_ptr<const Descriptor>(CreateDescriptor(fitted));
    trained.info.views = meta.at("train_views").get<size_t>();
    trained.info.failed_views = meta.at("failed_views").get<size_t>();
    trained.info.seconds = meta.at("seconds").get<double>();
    trained.info.entries = database->size();
    trained.info.from_cache = true;
    trained.info.cache_file = path;
    trained.database = std::move(database);
    return trained;
  } catch (const std::exception& e) {
    Log(LogLevel::kWarning, "training cache {} is unusable ({}); training again", path, e.what());
    return std::nullopt;
  }
}

struct ViewJob {
  size_t object;
  size_t view;
  ViewPoint view_point;
};

// What one training view gave one descriptor.
struct ViewResult {
  bool described = false;
  Signature signature;
  TrainingView view;
};

// One training view as the descriptors see it: rendered (into *view, which must outlive the
// observation; the renderer is created on first use) and preprocessed, or, with the sampler
// surface, the whole-object sample, which skips both. Sets *cam_from_model to the view's pose.
Observation TrainingObservation(const ExperimentOptions& options, const ObjectModel& object,
                                const ViewJob& job, std::unique_ptr<Renderer>* renderer,
                                RenderedView* view, Cloud* cloud, Pose* cam_from_model) {
  Observation observation;
  observation.id = fmt::format("{}/train/{}", object.id, job.view);
  observation.training_object = object.id;
  if (options.train.sampler == ViewSetOptions::Sampler::kSurface) {
    SurfaceView surface =
        MakeSurfaceView(object, options.train, options.seed, "train", static_cast<int>(job.view));
    *cam_from_model = surface.cam_from_model;
    observation.points = std::move(surface.points);
    return observation;
  }
  if (*renderer == nullptr) *renderer = CreateOsmesaRenderer(options.camera, options.render);
  *cam_from_model = CamFromModelForView(job.view_point);
  (*renderer)->Render(object, *cam_from_model, options.lighting, view);
  view->object_id = object.id;
  BackProject(*view, cloud);
  observation.points = Preprocess(*cloud, view->mask, view->intrinsics, options.preprocess);
  observation.view = view;
  return observation;
}

// At most this many training views feed Descriptor::Fit: enough for colour statistics, and
// they are held in memory together.
constexpr size_t kMaxFitViews = 500;

// Replaces each to-train descriptor that learns from training by what it learned from a strided
// sample of the training views (object points only; the images are not kept).
void FitDescriptors(const ExperimentOptions& options, const Catalog& catalog,
                    const std::vector<ViewJob>& jobs, int threads,
                    const std::vector<size_t>& to_train, std::vector<TrainedDescriptor>* trained) {
  std::vector<size_t> learners;
  for (size_t d : to_train)
    if ((*trained)[d].descriptor->learns_from_training()) learners.push_back(d);
  if (learners.empty()) return;
  const size_t stride = (jobs.size() + kMaxFitViews - 1) / kMaxFitViews;
  std::vector<size_t> sample;
  for (size_t j = 0; j < jobs.size(); j += stride) sample.push_back(j);
  std::vector<Observation> observations(sample.size());
  std::atomic<size_t> next{0};
  ParallelFor(static_cast<size_t>(threads), threads, [&](size_t, int) {
    std::unique_ptr<Renderer> renderer;
    RenderedView view;
    Cloud cloud;
    Pose cam_from_model;
    for (size_t n = next.fetch_add(1); n < sample.size(); n = next.fetch_add(1)) {
      const ViewJob& job = jobs[sample[n]];
      observations[n] = TrainingObservation(options, catalog.objects[job.object], job, &renderer,
                                            &view, &cloud, &cam_from_model);
      observations[n].view = nullptr;  // the images are not kept
    }
  });
  std::vector<const Observation*> pointers;
  for (const Observation& observation : observations)
    if (!observation.points.empty()) pointers.push_back(&observation);
  for (size_t d : learners) {
    std::shared_ptr<const Descriptor> fitted = (*trained)[d].descriptor->Fit(pointers);
    EVALRUN_CHECK(fitted != nullptr, "a descriptor that learns from training fitted nothing");
    // What was learned can be large (CCH: a palette per object); the log gets its start.
    std::string learned = fitted->options().dump();
    if (learned.size() > 200) learned = learned.substr(0, 200) + "...";
    Log(LogLevel::kInfo, "{}: fitted to {} training views: {}", fitted->name(), pointers.size(),
        learned);
    (*trained)[d].descriptor = std::move(fitted);
    (*trained)[d].fitted = true;
  }
}

// The training views' options as the cache key sees them: the surface options only matter
// to the sampler surface, and leaving them out elsewhere keeps the caches trained before they
// existed.
std::string TrainViewsKey(const ViewSetOptions& train) {
  nlohmann::json j = WriteOptions(train);
  if (train.sampler != ViewSetOptions::Sampler::kSurface)
    for (const char* key : {"surface_points", "random_rotation", "surface_noise_mm"}) j.erase(key);
  return j.dump();
}

}  // namespace

std::string TrainingKey(const Experiment& experiment, const Catalog& catalog,
                        const DescriptorEntry& descriptor) {
  const ExperimentOptions& options = experiment.options;
  Hasher hasher;
  hasher.Add(GetBuildInfo().version).Add(std::to_string(kTrainingFormat));
  for (const ObjectModel& object : catalog.objects)
    hasher.Add(object.id).Add(std::to_string(object.content_hash));
  hasher.Add(WriteOptions(options.camera).dump())
      .Add(WriteOptions(options.render).dump())
      .Add(WriteOptions(options.lighting).dump())
      .Add(TrainViewsKey(options.train))
      .Add(WriteOptions(options.preprocess).dump());
  // Only random and surface training views depend on the seed; grids do not, and a new seed
  // keeps the cache.
  if (options.train.sampler == ViewSetOptions::Sampler::kRandom ||
      options.train.sampler == ViewSetOptions::Sampler::kSurface)
    hasher.Add(std::to_string(options.seed));
  hasher.Add(std::string(descriptor.descriptor->name())).Add(descriptor.options.dump());
  return hasher.HexDigest();
}

std::vector<TrainedDescriptor> TrainDescriptors(
    const Experiment& experiment, const Catalog& catalog,
    const std::vector<const DescriptorEntry*>& descriptors, const TrainSettings& settings,
    const std::vector<std::string>& keys) {
  EVALRUN_CHECK(keys.empty() || keys.size() == descriptors.size(), "one key per descriptor");
  const ExperimentOptions& options = experiment.options;
  std::vector<TrainedDescriptor> trained(descriptors.size());
  std::vector<size_t> to_train;
  for (size_t d = 0; d < descriptors.size(); ++d) {
    const std::string key =
        keys.empty() ? TrainingKey(experiment, catalog, *descriptors[d]) : keys[d];
    const std::string path = settings.cache_folder.empty()
                                 ? ""
                                 : fmt::format("{}/{}-{}.db", settings.cache_folder,
                                               descriptors[d]->descriptor->name(), key);
    std::optional<TrainedDescriptor> cached;
    if (!path.empty()) cached = LoadCached(path, key, descriptors[d]->descriptor);
    if (cached) {
      Log(LogLevel::kInfo, "{}: training database from the cache ({} entries, {})",
          descriptors[d]->label, cached->info.entries, path);
      trained[d] = std::move(*cached);
    } else {
      trained[d].key = key;
      trained[d].descriptor = descriptors[d]->descriptor;
      trained[d].info.cache_file = path;
      to_train.push_back(d);
    }
  }
  if (to_train.empty()) return trained;

  std::vector<ViewJob> jobs;
  std::vector<size_t> views_per_object(catalog.objects.size());
  for (size_t o = 0; o < catalog.objects.size(); ++o) {
    Rng rng = MakeRng(options.seed, {"views", "train", catalog.objects[o].id});
    const std::vector<ViewPoint> views = options.train.Generate(rng);
    views_per_object[o] = views.size();
    for (size_t v = 0; v < views.size(); ++v) jobs.push_back({o, v, views[v]});
  }
  std::string names;
  for (size_t d : to_train) names += (names.empty() ? "" : ", ") + descriptors[d]->label;
  Log(LogLevel::kInfo, "training {} on {} views of {} objects", names, jobs.size(),
      catalog.objects.size());

  const int threads = ResolveThreadCount(settings.threads);
  FitDescriptors(options, catalog, jobs, threads, to_train, &trained);

  // results[job][i]: to_train[i]'s result on jobs[job].
  std::vector<std::vector<ViewResult>> results(jobs.size(),
                                               std::vector<ViewResult>(to_train.size()));
  std::atomic<size_t> next{0};
  Progress progress("training", jobs.size(), settings.progress);
  Timer wall;
  ParallelFor(static_cast<size_t>(threads), threads, [&](size_t, int) {
    std::unique_ptr<Renderer> renderer;
    RenderedView view;
    Cloud cloud;
    for (size_t j = next.fetch_add(1); j < jobs.size(); j = next.fetch_add(1)) {
      const ViewJob& job = jobs[j];
      Pose cam_from_model;
      const Observation observation = TrainingObservation(
          options, catalog.objects[job.object], job, &renderer, &view, &cloud, &cam_from_model);
      Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
      for (const auto& p : observation.points.xyz) centroid += p;
      if (!observation.points.empty()) centroid /= static_cast<float>(observation.points.size());
      for (size_t i = 0; i < to_train.size(); ++i) {
        ViewResult& result = results[j][i];
        result.view.cam_from_model = cam_from_model;
        result.view.centroid_cam = centroid;
        if (observation.points.empty()) continue;
        try {
          result.signature = trained[to_train[i]].descriptor->Compute(observation);
        } catch (const DescriptorError&) {
          continue;  // counted as a failed training view
        }
        if (result.signature.empty()) continue;
        result.described = true;
        result.view.frames = result.signature.frames;
        result.view.frame_valid = result.signature.frame_valid;
      }
      progress.Advance();
    }
  });
  progress.Finish();
  const double seconds = wall.ElapsedSeconds();

  for (size_t i = 0; i < to_train.size(); ++i) {
    TrainedDescriptor& t = trained[to_train[i]];
    const Descriptor& descriptor = *t.descriptor;
    auto database = std::make_shared<Database>(descriptor.dimension());
    t.views.resize(catalog.objects.size());
    for (size_t o = 0; o < catalog.objects.size(); ++o) t.views[o].resize(views_per_object[o]);
    for (size_t j = 0; j < jobs.size(); ++j) {
      ViewResult& result = results[j][i];
      t.views[jobs[j].object][jobs[j].view] = std::move(result.view);
      if (!result.described) {
        ++t.info.failed_views;
        continue;
      }
      database->AddSignature(result.signature.histograms, static_cast<int32_t>(jobs[j].object),
                             static_cast<int32_t>(jobs[j].view));
      ++t.info.views;
    }
    // The training views are shared by the descriptors trained together: each is charged the
    // whole wall time (what training it alone would have cost, rendering included, roughly).
    t.info.seconds = seconds;
    t.info.entries = database->size();
    if (database->empty())
      throw InputError(fmt::format(
          "{}: descriptors: {} could not describe any of the {} training views (too few points? "
          "check camera, train views and preprocess)",
          experiment.config_path, descriptors[to_train[i]]->label, jobs.size()));
    if (t.info.failed_views > 0)
      Log(LogLevel::kWarning, "{}: {} of {} training views could not be described",
          descriptors[to_train[i]]->label, t.info.failed_views, jobs.size());
    if (!t.info.cache_file.empty()) {
      database->set_metadata(MetadataOf(t));
      std::error_code ec;
      std::filesystem::create_directories(settings.cache_folder, ec);
      database->Save(t.info.cache_file);
    }
    t.database = std::move(database);
  }
  return trained;
}

}  // namespace evalrun
