// evalrun: the command-line front end. Subcommands: run (the default: `evalrun CONFIG`),
// render (one view to files), list (options, objects).

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "config/fields.h"
#include "dataset/catalog.h"
#include "dataset/manifest.h"
#include "perturb/perturbation.h"
#include "preprocess/view_io.h"
#include "render/renderer.h"
#include "report/catalog_report.h"
#include "runner/catalog_run.h"
#include "runner/experiment.h"
#include "util/build_info.h"
#include "util/error.h"
#include "util/log.h"
#include "util/process.h"
#include "util/random.h"

namespace evalrun {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr int kExitInternalError = 3;

std::string JoinArguments(int argc, char** argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) line += (i ? " " : "") + std::string(argv[i]);
  return line;
}

// Fails before any work when results could not be written, so a long run never ends in a
// permission error.
void EnsureWritableFolder(const std::string& folder, const char* what) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec || ::access(folder.c_str(), W_OK) != 0)
    throw InputError(fmt::format("{}: {}: cannot create or write this folder", what, folder));
}

struct RunArguments {
  std::string config;
  std::vector<std::string> overrides;
  std::string out;
  int threads = 0;
  bool quiet = false;
};

int Run(const RunArguments& args, const std::string& command_line) {
  if (args.threads < 0)
    throw InputError(fmt::format("--threads: expected >= 0, found {}", args.threads));
  RunContext context;
  context.command_line = command_line;
  context.start_time = UtcNowIso8601();
  const Experiment experiment = LoadExperiment(args.config, args.overrides);
  const ExperimentOptions& options = experiment.options;
  const std::string folder = !args.out.empty()                ? args.out
                             : !options.output.folder.empty() ? options.output.folder
                                                              : "results/" + options.name;
  EnsureWritableFolder(folder, args.out.empty() ? "output.folder" : "--out");
  const Catalog catalog = LoadCatalog(experiment.dataset_path, options.objects);
  if (catalog.objects.empty())
    throw InputError(experiment.dataset_path +
                     ": objects: expected at least one object, found none");

  CatalogRunSettings settings;
  settings.threads = args.threads;
  settings.progress = !args.quiet;
  if (options.output.write_views) settings.views_folder = folder + "/views";
  const CatalogRunResult result = RunCatalog(experiment, catalog, settings);
  context.threads = result.threads;
  context.end_time = UtcNowIso8601();
  WriteCatalogReport(experiment, context, result, folder);
  std::cout << "# " << options.name << " (" << experiment.dataset_path << ")\n\n"
            << CatalogSummaryMarkdown(result) << "\nresults: " << folder << "\n";
  return kExitOk;
}

struct RenderArguments {
  std::string config;
  std::vector<std::string> overrides;
  std::string dataset;
  std::string object;
  double azimuth_deg = 0, elevation_deg = 30, distance = 0.8, roll_deg = 0;
  std::string out;
};

int Render(const RenderArguments& args) {
  ExperimentOptions options;
  std::shared_ptr<const PerturbationChain> chain;
  std::string dataset_path = args.dataset;
  if (!args.config.empty()) {
    const Experiment experiment = LoadExperiment(args.config, args.overrides);
    options = experiment.options;
    chain = experiment.perturb;
    if (dataset_path.empty()) dataset_path = experiment.dataset_path;
  } else if (!args.overrides.empty()) {
    // --set without a config applies to an empty one (camera.*, lighting.*, render.*).
    Document document;
    document.path = "--set";
    document.root = nlohmann::json::object();
    for (const auto& assignment : args.overrides) ApplyOverride(assignment, &document);
    ReadOptions(document, document.root, "", &options);
  }
  if (dataset_path.empty()) throw InputError("--dataset: expected a dataset manifest, found none");
  if (!(args.distance > 0))
    throw InputError(fmt::format("--distance: expected > 0 m, found {}", args.distance));
  if (std::abs(args.elevation_deg) > 90)
    throw InputError(
        fmt::format("--elevation: expected -90..90 degrees, found {}", args.elevation_deg));
  EnsureWritableFolder(args.out, "--out");
  const Catalog catalog = LoadCatalog(dataset_path, {args.object});
  const ObjectModel& object = catalog.Find(args.object);
  ViewPoint view_point{args.azimuth_deg * kDegToRad, args.elevation_deg * kDegToRad, args.distance,
                       args.roll_deg * kDegToRad};
  // The config's test-view perturbations apply here too, seeded from its seed and the object.
  if (chain == nullptr)
    chain = std::make_shared<const PerturbationChain>(CreatePerturbationChain(options.perturb));
  RenderSetup setup{CamFromModelForView(view_point), options.lighting};
  PerturbationRecord record;
  Rng before = MakeRng(options.seed, {"render-perturb-before", object.id});
  chain->BeforeRender(&setup, &record, before);
  auto renderer = CreateOsmesaRenderer(options.camera, options.render);
  RenderedView view;
  renderer->Render(object, setup.cam_from_model, setup.lighting, &view);
  view.object_id = object.id;
  Rng after = MakeRng(options.seed, {"render-perturb-after", object.id});
  chain->Apply(&view, &record, after);
  WriteViewFiles(view, setup.lighting, args.out);
  std::cout << fmt::format("{}: {} pixels covered, written to {}\n", object.id,
                           view.CountMaskPixels(), args.out);
  return kExitOk;
}

void PrintFieldDocs(const std::vector<FieldDoc>& rows) {
  size_t key_width = 0, type_width = 0;
  for (const auto& r : rows) {
    key_width = std::max(key_width, r.key.size());
    type_width = std::max(type_width, r.type.size());
  }
  for (const auto& r : rows) {
    std::cout << fmt::format("  {:<{}}  {:<{}}  {}{}\n", r.key, key_width, r.type, type_width,
                             r.doc,
                             r.default_value.empty() ? "" : " [default " + r.default_value + "]");
  }
}

void PrintOptionDocs() {
  std::cout << "Experiment config keys (JSON or YAML; `extends: base.json` starts from another "
               "config; `--set key.path=value` overrides any of them):\n\n";
  PrintFieldDocs(DocumentOptions<ExperimentOptions>());
  std::cout << "\nPerturbation types and their options (entries of `perturb`: "
               "{\"type\": T, ...options}; sweep axes perturb.<type>.<option>):\n\n";
  PrintFieldDocs(DocumentPerturbations());
  std::cout << "\nDataset manifest keys (datasets/*.json|yaml; see datasets/README.md):\n\n";
  PrintFieldDocs(DocumentOptions<ManifestOptions>());
}

int ListObjects(const std::string& dataset) {
  if (dataset.empty()) throw InputError("--dataset: expected a dataset manifest, found none");
  const Catalog catalog = LoadCatalog(dataset);
  std::cout << fmt::format("{} ({} objects)\n", catalog.name, catalog.objects.size());
  for (const auto& o : catalog.objects) {
    const Eigen::Vector3f size = o.mesh.Bounds().sizes() * 1000.0f;
    std::cout << fmt::format(
        "  {:<24} {:>8} {:<10} {:.0f}x{:.0f}x{:.0f} mm  symmetry {}  {}\n", o.id,
        o.mesh.is_point_cloud ? o.mesh.vertex_count() : o.mesh.triangle_count(),
        o.mesh.is_point_cloud ? "points" : "triangles", size.x(), size.y(), size.z(),
        ToString(o.symmetry.kind), o.source);
  }
  return kExitOk;
}

int Main(int argc, char** argv) {
  ConfigureAllocatorForThroughput();
  // `evalrun CONFIG ...` is `evalrun run CONFIG ...`.
  std::vector<std::string> arguments(argv + 1, argv + argc);
  static const char* kSubcommands[] = {"run", "render", "list"};
  if (!arguments.empty() && arguments[0][0] != '-' &&
      std::find(std::begin(kSubcommands), std::end(kSubcommands), arguments[0]) ==
          std::end(kSubcommands)) {
    arguments.insert(arguments.begin(), "run");
  }
  std::reverse(arguments.begin(), arguments.end());  // CLI11 takes them in reverse

  CLI::App app{"evalrun: offline benchmark harness for RGB-D object recognition and 6D pose"};
  app.require_subcommand(1);
  app.set_version_flag("--version",
                       GetBuildInfo().version + " (" + GetBuildInfo().git_revision + ")");

  RunArguments run_args;
  CLI::App* run = app.add_subcommand("run", "run an experiment config (the default subcommand)");
  run->add_option("config", run_args.config, "experiment config (.json, .yaml, .yml)")->required();
  run->add_option("--set", run_args.overrides,
                  "override a config value: key.path=value (repeatable)");
  run->add_option("--out", run_args.out,
                  "results folder (default: output.folder or results/<name>)");
  run->add_option("--threads", run_args.threads, "worker threads (0 = all cores)");
  run->add_flag("--quiet", run_args.quiet, "no progress lines");

  RenderArguments render_args;
  CLI::App* render = app.add_subcommand("render", "render one view of one object to files");
  render->add_option("--dataset", render_args.dataset, "dataset manifest");
  render->add_option("--object", render_args.object, "object id")->required();
  render->add_option("--azimuth", render_args.azimuth_deg,
                     "camera azimuth about the model's z, degrees");
  render->add_option("--elevation", render_args.elevation_deg, "camera elevation, degrees");
  render->add_option("--distance", render_args.distance, "camera distance, metres");
  render->add_option("--roll", render_args.roll_deg, "in-plane roll, degrees");
  render->add_option("--out", render_args.out, "output folder")->required();
  render->add_option("--config", render_args.config,
                     "take camera, lighting and render settings from a config");
  render->add_option("--set", render_args.overrides, "override a config value: key.path=value");

  std::string list_what, list_dataset;
  CLI::App* list = app.add_subcommand("list", "list config options or a dataset's objects");
  list->add_option("what", list_what, "options | objects")
      ->required()
      ->check(CLI::IsMember({"options", "objects"}));
  list->add_option("--dataset", list_dataset, "dataset manifest (for objects)");

  try {
    app.parse(arguments);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }
  if (run->parsed()) {
    if (run_args.quiet) SetLogLevel(LogLevel::kWarning);
    return Run(run_args, JoinArguments(argc, argv));
  }
  if (render->parsed()) return Render(render_args);
  if (list_what == "options") {
    PrintOptionDocs();
    return kExitOk;
  }
  return ListObjects(list_dataset);
}

}  // namespace
}  // namespace evalrun

int main(int argc, char** argv) {
  try {
    return evalrun::Main(argc, argv);
  } catch (const evalrun::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return evalrun::kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return evalrun::kExitInternalError;
  }
}
