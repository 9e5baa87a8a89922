// evalrun: the command-line front end. Subcommands: run (the default: `evalrun CONFIG`),
// render (one view to files), report (tables of a finished run), merge (shards into one run),
// show (one trial's view again, with its poses), list (options, objects), plan (a config's size,
// time and power before it runs).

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
#include "descriptors/descriptor.h"
#include "geometry/angles.h"
#include "perturb/corruption.h"
#include "perturb/perturbation.h"
#include "preprocess/view_io.h"
#include "render/renderer.h"
#include "report/bop_export.h"
#include "report/catalog_report.h"
#include "report/check.h"
#include "report/compare.h"
#include "report/html_report.h"
#include "report/manifest.h"
#include "report/plan_report.h"
#include "report/robustness.h"
#include "report/run_report.h"
#include "report/scene_pictures.h"
#include "report/show_trial.h"
#include "report/summary_tables.h"
#include "report/thumbnails.h"
#include "runner/catalog_run.h"
#include "runner/experiment.h"
#include "runner/pipeline.h"
#include "runner/run.h"
#include "util/build_info.h"
#include "util/error.h"
#include "util/files.h"
#include "util/log.h"
#include "util/parallel.h"
#include "util/process.h"
#include "util/random.h"
#include "util/timer.h"

namespace evalrun {
namespace {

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
  bool resume = false;
  std::string shard;  // "K/N"
  std::string cache;
  bool no_cache = false;
  std::string check;  // baseline summary.json
  double tolerance = 0.02;
  std::string junit, summary_md;  // the check's comparison for other CI systems
};

// "K/N" with 1 <= K <= N.
std::pair<int, int> ParseShard(const std::string& text) {
  int k = 0, n = 0;
  char slash = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &k, &slash, &n, &rest) != 3 || slash != '/' || n < 1 ||
      k < 1 || k > n)
    throw InputError(
        fmt::format("--shard: expected K/N with 1 <= K <= N (e.g. 2/8), found \"{}\"", text));
  return {k - 1, n};
}

// Prints the regression table, writes --junit and --summary-md, and returns the exit code of
// `--check`.
int ReportCheck(const nlohmann::json& summary, const nlohmann::json& baseline,
                const RunArguments& args) {
  const std::string& baseline_path = args.check;
  const double tolerance = args.tolerance;
  CheckOptions check_options;
  check_options.tolerance = tolerance;
  const CheckResult check = CheckAgainstBaseline(summary, baseline, baseline_path, check_options);
  if (!args.junit.empty())
    WriteFileAtomic(args.junit, CheckJUnitXml(check, summary.value("experiment", ""), baseline_path,
                                              tolerance));
  if (!args.summary_md.empty())
    WriteFileAtomic(args.summary_md, CheckMarkdown(check, baseline_path, tolerance));
  if (!check.table.empty()) std::cout << "\n" << check.table;
  if (check.regressions.empty()) {
    std::cout << fmt::format("\ncheck: {} rates compared with {}: none fell by more than {}\n",
                             check.compared, baseline_path, tolerance);
    return kExitOk;
  }
  std::cout << fmt::format("\ncheck FAILED: {} of {} rates fell by more than {} against {}\n",
                           check.regressions.size(), check.compared, tolerance, baseline_path);
  return kExitCheckFailed;
}

// Writes FOLDER/report/index.html (or `out`) and says where, how big and how long it took.
void WriteHtml(const std::string& folder, const std::string& out, int gallery,
               const std::string& reference = "") {
  Timer timer;
  HtmlReportOptions options;
  options.gallery.per_row = gallery;
  options.reference = reference;
  const HtmlReportResult report = WriteHtmlReport(folder, out, options);
  Log(LogLevel::kInfo, "report: {} ({:.1f} MB page, {} gallery images, {:.1f} MB; {:.1f} s){}",
      report.index, report.html_bytes / 1048576.0, report.images, report.image_bytes / 1048576.0,
      timer.ElapsedSeconds(), report.gallery_note.empty() ? "" : "; " + report.gallery_note);
}

// The end of a run or merge: FOLDER/report/index.html. The page is a view of the results, not
// one of them: when it cannot be made, say so and keep the run's exit code.
void WriteHtmlOrWarn(const std::string& folder, int gallery) {
  try {
    WriteHtml(folder, folder + "/report", gallery);
  } catch (const std::exception& e) {
    Log(LogLevel::kWarning, "report: no HTML report: {}", e.what());
  }
}

void PrintSummaryTables(const nlohmann::json& summary, const std::string& folder) {
  // A suite's grid is 19 x 5 conditions a pipeline: its leaderboard is what to read first.
  if (IsCorruptionSuite(summary) && FileExists(folder + "/robustness.md")) {
    std::cout << ReadFile(folder + "/robustness.md") << "\nresults: " << folder << "\n";
    return;
  }
  const auto name = summary.find("experiment");
  std::cout << "# " << (name != summary.end() && name->is_string() ? name->get<std::string>() : "")
            << "\n\nrecognition rate (top-1)\n\n"
            << SummaryTable(summary, TableFormat::kMarkdown, "recognition_rate")
            << "\npose success rate\n\n"
            << SummaryTable(summary, TableFormat::kMarkdown, "pose_success_rate")
            << "\nmedian feature time (ms)\n\n"
            << SummaryTable(summary, TableFormat::kMarkdown, "time_ms.feature")
            << "\nresults: " << folder << "\n";
}

int RunTrials(const RunArguments& args, const Experiment& experiment, const Catalog& catalog,
              const std::string& folder, RunContext context) {
  const ExperimentOptions& options = experiment.options;
  // The baseline is read before any work: a missing or broken one is a run that did not start.
  nlohmann::json baseline;
  if (!(args.tolerance >= 0 && args.tolerance <= 1))
    throw InputError(fmt::format("--tolerance: expected 0..1, found {}", args.tolerance));
  if ((!args.junit.empty() || !args.summary_md.empty()) && args.check.empty())
    throw InputError("--junit and --summary-md: expected --check BASELINE, found none");
  for (const auto& [file, flag] :
       {std::pair{&args.junit, "--junit"}, std::pair{&args.summary_md, "--summary-md"}})
    if (!file->empty()) {
      const std::string parent = std::filesystem::path(*file).parent_path().string();
      EnsureWritableFolder(parent.empty() ? "." : parent, flag);
    }
  if (!args.check.empty()) {
    baseline = LoadSummary(args.check);
    // Its rows and their types are held against the rows this run will have (a shard's rows
    // are only its conditions': those pair up after the run).
    nlohmann::json skeleton = SummarySkeleton(SummaryPlan::Of(experiment, {}));
    if (!args.shard.empty() && ParseShard(args.shard).second > 1) skeleton = baseline;
    CheckOptions check_options;
    check_options.tolerance = args.tolerance;
    CheckAgainstBaseline(skeleton, baseline, args.check, check_options);
  }
  RunSettings settings;
  settings.threads = args.threads;
  settings.progress = !args.quiet;
  settings.out_folder = folder;
  settings.resume = args.resume;
  if (!args.shard.empty())
    std::tie(settings.shard_index, settings.shard_count) = ParseShard(args.shard);
  if (!args.no_cache) {
    settings.cache_folder = !args.cache.empty()                    ? args.cache
                            : !options.output.cache_folder.empty() ? options.output.cache_folder
                                                                   : "results/.cache";
    EnsureWritableFolder(settings.cache_folder,
                         args.cache.empty() ? "output.cache_folder" : "--cache");
  }
  if (options.output.write_views) settings.views_folder = folder + "/views";
  const std::vector<std::string> caps = WallClockCaps(experiment);
  for (const std::string& cap : caps)
    Log(LogLevel::kWarning,
        "{}: wall-clock cap {}: results may depend on this machine's speed and load",
        experiment.config_path, cap);
  const RunResult result = RunExperiment(experiment, catalog, settings);

  context.threads = result.threads;
  context.end_time = UtcNowIso8601();
  nlohmann::json summary = MakeSummary(SummaryPlan::Of(experiment, result.train), result.rows);
  summary["config_hash"] = experiment.hash;
  summary["shard"] = fmt::format("{}/{}", settings.shard_index + 1, settings.shard_count);
  WriteRunFiles(folder, result.rows, options.sweep, summary, options.output.plots);
  WriteBopResults(folder, experiment, catalog, result.rows);
  WriteScenePictures(folder, experiment, catalog, result.rows);
  nlohmann::json manifest = MakeManifest(experiment, context);
  manifest["shard"] = summary["shard"];
  manifest["test_cases"] = result.test_cases;
  manifest["test_cases_total"] = result.test_cases_total;
  manifest["test_cases_resumed"] = result.test_cases_resumed;
  manifest["trials"] = result.rows.size();
  manifest["wall_seconds"] = result.wall_seconds;
  manifest["cache_folder"] = settings.cache_folder;
  manifest["wall_clock_caps"] = caps;
  manifest["inputs_hash"] = result.inputs_hash;
  WriteFileAtomic(folder + "/manifest.json", manifest.dump(2) + "\n");
  // Everything is written: the journal has done its job.
  std::filesystem::remove(folder + "/" + kJournalFile);
  // A shard's page would show a part: the merge's is the one to read.
  if (options.output.html && settings.shard_count == 1)
    WriteHtmlOrWarn(folder, options.output.gallery);
  PrintSummaryTables(summary, folder);
  if (!args.check.empty()) return ReportCheck(summary, baseline, args);
  return kExitOk;
}

// More workers than this many per core only add memory and contention.
constexpr int kMaxThreadsPerCore = 4;
// What one worker holds per camera pixel (views, clouds, render targets; measured ~36 B).
constexpr int64_t kWorkerBytesPerPixel = 40;

// Refuses a camera and thread count whose per-worker buffers would not fit this machine's
// memory: a bad_alloc hours into a run helps nobody.
void CheckWorkerMemory(const Intrinsics& camera, int threads) {
  const int64_t pages = ::sysconf(_SC_PHYS_PAGES), page_size = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) return;
  const double physical = static_cast<double>(pages) * static_cast<double>(page_size);
  const double needed = static_cast<double>(int64_t{camera.width} * camera.height) *
                        kWorkerBytesPerPixel * ResolveThreadCount(threads);
  if (needed > 0.75 * physical)
    throw InputError(fmt::format(
        "camera: a {} x {} camera needs about {:.1f} GiB for {} workers, more than 3/4 of this "
        "machine's {:.1f} GiB: use fewer --threads or a smaller camera",
        camera.width, camera.height, needed / (1 << 30), ResolveThreadCount(threads),
        physical / (1 << 30)));
}

// --resume continues a run of this config only: a finished folder of another config is not
// silently replaced.
void CheckResumeTarget(const std::string& folder, const Experiment& experiment) {
  const std::string manifest_path = folder + "/manifest.json";
  if (FileExists(folder + "/" + kJournalFile) || !FileExists(manifest_path)) return;
  const nlohmann::json manifest = nlohmann::json::parse(ReadFile(manifest_path), nullptr, false);
  const bool ours = manifest.is_object() && manifest.contains("config_hash") &&
                    manifest["config_hash"] == experiment.hash;
  if (!ours)
    throw InputError(fmt::format(
        "{}: config_hash: expected {} (this config) to resume, found {}: the folder holds a "
        "finished run of another config; choose another --out",
        manifest_path, experiment.hash,
        manifest.is_object() && manifest.contains("config_hash") ? manifest["config_hash"].dump()
                                                                 : "none"));
}

int Run(const RunArguments& args, const std::string& command_line) {
  const int max_threads = kMaxThreadsPerCore * ResolveThreadCount(0);
  if (args.threads < 0 || args.threads > max_threads)
    throw InputError(
        fmt::format("--threads: expected 0..{} ({} per core; 0 = one per core), "
                    "found {}",
                    max_threads, kMaxThreadsPerCore, args.threads));
  RunContext context;
  context.command_line = command_line;
  context.start_time = UtcNowIso8601();
  const Experiment experiment = LoadExperiment(args.config, args.overrides);
  const ExperimentOptions& options = experiment.options;
  const std::string folder = !args.out.empty()                ? args.out
                             : !options.output.folder.empty() ? options.output.folder
                                                              : "results/" + options.name;
  EnsureWritableFolder(folder, args.out.empty() ? "output.folder" : "--out");
  const FolderLock lock(folder, args.out.empty() ? "output.folder" : "--out");
  if (args.resume) CheckResumeTarget(folder, experiment);
  CheckWorkerMemory(options.camera, args.threads);
  const Catalog catalog = LoadCatalog(experiment.dataset_path, options.objects);
  if (catalog.objects.empty())
    throw InputError(experiment.dataset_path +
                     ": objects: expected at least one object, found none");
  if (!experiment.descriptors.empty()) return RunTrials(args, experiment, catalog, folder, context);
  if (!args.check.empty() || args.resume || !args.shard.empty())
    throw InputError(args.config +
                     ": descriptors: expected at least one descriptor for --check, --resume or "
                     "--shard, found none (without descriptors a run only surveys the views)");

  // Without descriptors: a survey of what every view shows and how fast it renders.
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
  bool corruption_grid = false;
};

// OUT/corruptions.png: the view under every corruption of the suite at severities 1 to 5 beside
// the clean view, colour above depth, each rendered and perturbed as a trial would be.
// `object` rendered from `setup` (changed by the chain's BeforeRender) and perturbed by `chain`,
// seeded from the experiment seed and the object as `evalrun render` seeds it.
RenderedView RenderPerturbed(Renderer& renderer, const ObjectModel& object, uint64_t seed,
                             const PerturbationChain& chain, RenderSetup* setup) {
  PerturbationRecord record;
  Rng before = MakeRng(seed, {"render-perturb-before", object.id});
  chain.BeforeRender(setup, &record, before);
  RenderedView view;
  renderer.Render(object, setup->cam_from_model, setup->lighting, &view);
  view.object_id = object.id;
  Rng after = MakeRng(seed, {"render-perturb-after", object.id});
  chain.Apply(&view, &record, after);
  return view;
}

void WriteCorruptionGrid(Renderer& renderer, const ObjectModel& object, uint64_t seed,
                         const RenderSetup& clean_setup, const std::string& out) {
  const auto render = [&](const PerturbationChain& chain) {
    RenderSetup setup = clean_setup;
    return RenderPerturbed(renderer, object, seed, chain, &setup);
  };
  const RenderedView clean = render(PerturbationChain());
  std::vector<std::vector<RenderedView>> views;
  ContactSheet sheet;
  sheet.width = clean.width();
  sheet.height = clean.height();
  sheet.crop =
      CropAround(clean.x_begin, clean.x_end, clean.y_begin, clean.y_end, sheet.width, sheet.height);
  float near = 1e9f, far = 0;
  for (size_t i = 0; i < clean.depth.size(); ++i)
    if (clean.mask[i] && clean.depth[i] > 0)
      near = std::min(near, clean.depth[i]), far = std::max(far, clean.depth[i]);
  sheet.near_m = near < far ? near - 0.05f : 0.5f;
  sheet.far_m = near < far ? far + 0.05f : 1.5f;
  sheet.column_labels = {"clean", "severity 1", "2", "3", "4", "5"};
  for (const CorruptionSpec& spec : CorruptionSuite()) {
    sheet.row_labels.push_back(spec.name);
    std::vector<RenderedView>& row = views.emplace_back();
    row.push_back(clean);
    for (int severity = 1; severity <= 5; ++severity)
      row.push_back(render(CreatePerturbationChain(CorruptionPerturbationJson(spec, severity))));
  }
  for (const auto& row : views) {
    auto& cells = sheet.cells.emplace_back();
    for (const RenderedView& view : row) cells.push_back({&view.rgb, &view.depth});
  }
  const std::string path = out + "/corruptions.png";
  const size_t bytes = WriteContactSheet(path, sheet);
  std::cout << fmt::format("{}: {} corruptions x 5 severities, {:.1f} MB\n", path,
                           CorruptionSuite().size(), bytes / 1048576.0);
}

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
    // The keys a run requires are not this command's: name it, and take --dataset.
    document.root = {{"name", "render"},
                     {"dataset", dataset_path.empty() ? "(--dataset)" : dataset_path}};
    for (const auto& assignment : args.overrides) ApplyOverride(assignment, &document);
    ReadOptions(document, document.root, "", &options);
  }
  if (dataset_path.empty()) throw InputError("--dataset: expected a dataset manifest, found none");
  for (const auto& [flag, value] : {std::pair{"--azimuth", args.azimuth_deg},
                                    {"--elevation", args.elevation_deg},
                                    {"--distance", args.distance},
                                    {"--roll", args.roll_deg}})
    if (!std::isfinite(value))
      throw InputError(fmt::format("{}: expected a finite number, found {}", flag, value));
  if (!(args.distance > 0))
    throw InputError(fmt::format("--distance: expected > 0 m, found {}", args.distance));
  if (std::abs(args.elevation_deg) > 90)
    throw InputError(
        fmt::format("--elevation: expected -90..90 degrees, found {}", args.elevation_deg));
  EnsureWritableFolder(args.out, "--out");
  const Catalog catalog = LoadCatalog(dataset_path, {args.object});
  const ObjectModel& object = catalog.Find(args.object);
  ViewPoint view_point{DegToRad(args.azimuth_deg), DegToRad(args.elevation_deg), args.distance,
                       DegToRad(args.roll_deg)};
  // The config's test-view perturbations apply here too, seeded from its seed and the object.
  if (chain == nullptr)
    chain = std::make_shared<const PerturbationChain>(CreatePerturbationChain(options.perturb));
  RenderSetup setup{CamFromModelForView(view_point), options.lighting};
  auto renderer = CreateOsmesaRenderer(options.camera, options.render);
  const RenderedView view = RenderPerturbed(*renderer, object, options.seed, *chain, &setup);
  WriteViewFiles(view, setup.lighting, args.out);
  // From the view before the config's own perturbations: the grid's first column is clean.
  if (args.corruption_grid)
    WriteCorruptionGrid(*renderer, object, options.seed,
                        RenderSetup{CamFromModelForView(view_point), options.lighting}, args.out);
  std::cout << fmt::format("{}: {} pixels covered, written to {}\n", object.id,
                           view.CountMaskPixels(), args.out);
  return kExitOk;
}

// A results folder or a summary.json (a committed baseline, say).
std::string SummaryPath(const std::string& folder_or_file) {
  return IsFolder(folder_or_file) ? folder_or_file + "/summary.json" : folder_or_file;
}

// `evalrun report DIR --confusion`: per pipeline and condition, what each object was taken for.
int ReportConfusion(const std::string& run, TableFormat format) {
  if (!IsFolder(run))
    throw InputError(run + ": --confusion: expected a results folder (with trials.csv), found " +
                     (FileExists(run) ? "a file" : "nothing"));
  const SummaryPlan plan = PlanFromSummary(LoadSummary(SummaryPath(run)), SummaryPath(run));
  std::cout << ConfusionTables(MakeConfusion(plan, ReadTrialsCsv(run + "/trials.csv", plan.sweep)),
                               format);
  return kExitOk;
}

struct ReportArguments {
  std::vector<std::string> runs;
  bool compare = false;
  std::string format = "md", metric = "recognition_rate", intervals = "pm", layout = "auto";
  bool by_object = false, confusion = false, pairwise = false, html = false;
  bool robustness = false;
  std::string reference;  // --robustness and --html: the corruption scores' reference row
  std::string out;        // --html: the page's folder (default RUN/report)
  int gallery = 8;
};

int Report(const ReportArguments& args) {
  const std::vector<std::string>& runs = args.runs;
  const bool compare = args.compare, by_object = args.by_object;
  const std::string& metric = args.metric;
  TableOptions table_options;
  table_options.intervals = ParseIntervalStyle(args.intervals);
  table_options.layout = ParseTableLayout(args.layout);
  if (args.html) {
    if (compare || by_object || args.pairwise || args.confusion || runs.size() != 1)
      throw InputError(
          "report --html: expected one results folder, without --compare, --by-object, "
          "--confusion or --pairwise");
    if (!IsFolder(runs.front()))
      throw InputError(runs.front() + ": --html: expected a results folder, found " +
                       (FileExists(runs.front()) ? "a file" : "nothing"));
    if (args.gallery < 0 || args.gallery > 1000)
      throw InputError(fmt::format("--gallery: expected 0 to 1000, found {}", args.gallery));
    WriteHtml(runs.front(), args.out.empty() ? runs.front() + "/report" : args.out, args.gallery,
              args.reference);
    return kExitOk;
  }
  if (!args.out.empty()) throw InputError("report --out: expected --html");
  if (args.robustness) {
    if (compare || by_object || args.pairwise || args.confusion || runs.size() != 1)
      throw InputError(
          "report --robustness: expected one results folder (or summary.json), without "
          "--compare, --by-object, --confusion or --pairwise");
    const std::string path = SummaryPath(runs.front());
    const nlohmann::json summary = LoadSummary(path);
    std::cout << RobustnessTables(
        MakeRobustness(summary, args.reference.empty() ? DefaultReference(summary) : args.reference,
                       path),
        ParseTableFormat(args.format));
    return kExitOk;
  }
  if (!args.reference.empty())
    throw InputError("report --reference: expected --robustness or --html");
  if (args.confusion) {
    if (compare || by_object || args.pairwise || runs.size() != 1)
      throw InputError(
          "report --confusion: expected one results folder, without --compare, --by-object or "
          "--pairwise");
    return ReportConfusion(runs.front(), ParseTableFormat(args.format));
  }
  if (args.pairwise && compare)
    throw InputError("report --pairwise: expected one run, without --compare");
  if (runs.size() != (compare ? 2u : 1u))
    throw InputError(compare
                         ? "report --compare: expected two runs (folders or summary.json files)"
                         : "report: expected one run (folder or summary.json); two with --compare");
  const TableFormat table_format = ParseTableFormat(args.format);
  std::vector<nlohmann::json> summaries;
  for (const std::string& run : runs) {
    summaries.push_back(LoadSummary(SummaryPath(run)));
    CheckSummaryShape(summaries.back(), SummaryPath(run));
    if (by_object) {
      // Per object needs the trials: regroup them with the object as the last axis.
      if (!IsFolder(run))
        throw InputError(run +
                         ": --by-object: expected a results folder (with trials.csv), "
                         "found a file");
      const SummaryPlan plan = PlanFromSummary(summaries.back(), SummaryPath(run));
      summaries.back() = MakeSummaryByObject(plan, ReadTrialsCsv(run + "/trials.csv", plan.sweep));
    }
  }
  if (args.pairwise) {
    std::cout << PairwiseTables(summaries[0], table_format);
  } else if (compare) {
    const std::vector<std::string> metrics =
        metric == "all"
            ? std::vector<std::string>{"recognition_rate", "pose_success_rate", "bop.ar_mssd",
                                       "bop.ar_mspd",      "rot_err_deg",       "trans_err_mm",
                                       "time_ms.feature"}
            : std::vector<std::string>{metric};
    for (const std::string& m : metrics) {
      if (metrics.size() > 1) std::cout << "\n" << ParseMetric(m).title << "\n\n";
      std::cout << CompareTable(summaries[0], summaries[1], table_format, m);
    }
  } else if (metric == "all") {
    std::cout << SummaryReport(summaries[0], table_format, table_options);
  } else {
    std::cout << SummaryTable(summaries[0], table_format, metric, table_options);
  }
  return kExitOk;
}

struct PlanArguments {
  std::string config;
  std::vector<std::string> overrides;
  std::string from;  // an earlier run's folder or summary.json
  double detect = 0, rate = std::nan(""), power = 0.8;
  int threads = 0;
};

// `evalrun plan CONFIG`: the run's size, time and power before it runs.
int Plan(const PlanArguments& args) {
  if (!(args.detect >= 0 && args.detect < 1))
    throw InputError(
        fmt::format("--detect: expected a difference in [0, 1), found {}", args.detect));
  if (!std::isnan(args.rate) && !(args.rate > 0 && args.rate <= 1))
    throw InputError(fmt::format("--rate: expected a rate in (0, 1], found {}", args.rate));
  if (!(args.power >= 0.5 && args.power <= 0.99))
    throw InputError(fmt::format("--power: expected 0.5 to 0.99, found {}", args.power));
  const int max_threads = kMaxThreadsPerCore * ResolveThreadCount(0);
  if (args.threads < 0 || args.threads > max_threads)
    throw InputError(fmt::format("--threads: expected 0..{}, found {}", max_threads, args.threads));
  const Experiment experiment = LoadExperiment(args.config, args.overrides);
  const Catalog catalog = LoadCatalog(experiment.dataset_path, experiment.options.objects);
  // The earlier run: --from, else the config's own results folder when it has a summary.
  const std::string folder = !experiment.options.output.folder.empty()
                                 ? experiment.options.output.folder
                                 : "results/" + experiment.options.name;
  const std::string from = !args.from.empty() ? SummaryPath(args.from) : folder + "/summary.json";
  nlohmann::json previous;
  const bool have_previous = !args.from.empty() || FileExists(from);
  if (have_previous) previous = LoadSummary(from);
  PlanQuestion question;
  question.detect = args.detect;
  question.rate = args.rate;
  question.power = args.power;
  question.threads = ResolveThreadCount(args.threads);
  std::cout << PlanReport(experiment, catalog.objects.size(), have_previous ? &previous : nullptr,
                          from, question);
  return kExitOk;
}

// `evalrun show`: the files of one trial's view and its pose overlays.
int Show(const std::string& folder, long long trial, const std::string& out) {
  // Folders are made as files are written: nothing is made for a folder that is not a run.
  const std::string target = !out.empty() ? out : fmt::format("{}/show/{}", folder, trial);
  const ShowResult shown = ShowTrial(folder, trial, target);
  std::cout << shown.summary;
  for (const std::string& file : shown.files) std::cout << file << "\n";
  return kExitOk;
}

// Joins the outputs of `--shard K/N` runs of one config into the unsharded run's files.
int Merge(const std::vector<std::string>& folders, const std::string& out, bool quiet) {
  std::vector<nlohmann::json> manifests;
  std::vector<bool> seen;
  std::string hash;
  int shard_count = 0;
  for (const std::string& folder : folders) {
    const std::string path = folder + "/manifest.json";
    nlohmann::json manifest = nlohmann::json::parse(ReadFile(path), nullptr, false);
    if (manifest.is_discarded() || !manifest.contains("shard") || !manifest["shard"].is_string() ||
        !manifest.contains("config_hash") || !manifest["config_hash"].is_string())
      throw InputError(path +
                       ": expected the manifest.json of a finished evalrun run, found "
                       "something else (is the shard still running?)");
    const auto [k, n] = ParseShard(manifest["shard"].get<std::string>());
    if (manifests.empty()) {
      hash = manifest["config_hash"].get<std::string>();
      shard_count = n;
      seen.assign(static_cast<size_t>(n), false);
    }
    if (manifest["config_hash"] != hash)
      throw InputError(
          fmt::format("{}: config_hash: expected {} (as {}), found {}: shards of "
                      "different configs",
                      path, hash, folders[0], manifest["config_hash"].dump()));
    // Shards run on other machines may have read other model or scene files.
    auto inputs = [](const nlohmann::json& m) {
      return m.contains("inputs_hash") ? m["inputs_hash"].dump() : std::string("none");
    };
    if (!manifests.empty() && inputs(manifest) != inputs(manifests.front()))
      throw InputError(fmt::format(
          "{}: inputs_hash: expected {} (as {}), found {}: the shards read different objects "
          "or scene files",
          path, inputs(manifests.front()), folders[0], inputs(manifest)));
    if (n != shard_count || seen[static_cast<size_t>(k)])
      throw InputError(
          fmt::format("{}: shard: expected one of the {} shards not given yet, "
                      "found {}",
                      path, shard_count, manifest["shard"].dump()));
    seen[static_cast<size_t>(k)] = true;
    manifests.push_back(std::move(manifest));
  }
  for (int k = 0; k < shard_count; ++k)
    if (!seen[static_cast<size_t>(k)])
      throw InputError(fmt::format("merge: expected all {} shards, found no shard {}/{}",
                                   shard_count, k + 1, shard_count));

  SummaryPlan plan;
  std::vector<TrialRow> rows;
  for (size_t i = 0; i < folders.size(); ++i) {
    const std::string summary_path = folders[i] + "/summary.json";
    const SummaryPlan shard_plan = PlanFromSummary(LoadSummary(summary_path), summary_path);
    if (i == 0) plan = shard_plan;
    // Each shard trained only the conditions it had trials of.
    for (size_t t = 0; t < plan.train.size() && t < shard_plan.train.size(); ++t)
      if (plan.train[t].views == 0) plan.train[t] = shard_plan.train[t];
    std::vector<TrialRow> shard_rows = ReadTrialsCsv(folders[i] + "/trials.csv", plan.sweep);
    const std::string detections_path = folders[i] + "/" + kDetectionsFile;
    if (FileExists(detections_path))
      for (TrialRow& row : ReadTrialsCsv(detections_path, plan.sweep)) {
        row.detection = true;
        shard_rows.push_back(std::move(row));
      }
    // A shard whose files were cut short (copied while running, a full disk) is not merged.
    const nlohmann::json& recorded = manifests[i]["trials"];
    if (!recorded.is_number_unsigned() || recorded.get<size_t>() != shard_rows.size())
      throw InputError(fmt::format(
          "{}/trials.csv: expected {} rows{} (the trials its manifest.json counts), found {}: "
          "the shard's files are incomplete",
          folders[i], recorded.dump(), FileExists(detections_path) ? " with detections.csv" : "",
          shard_rows.size()));
    rows.insert(rows.end(), std::make_move_iterator(shard_rows.begin()),
                std::make_move_iterator(shard_rows.end()));
  }
  // A test case lives in one shard with its rows in descriptor order: a stable sort by test case
  // restores the unsharded order.
  std::stable_sort(rows.begin(), rows.end(),
                   [](const TrialRow& a, const TrialRow& b) { return a.trial < b.trial; });
  // The BOP results and scene pictures need the experiment and its objects, as the run had:
  // read before anything is written.
  const Experiment experiment = ExperimentFromManifest(manifests[0], folders[0] + "/manifest.json");
  Catalog catalog;
  try {
    catalog = LoadCatalog(experiment.dataset_path, experiment.options.objects);
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) +
                     " (merge reads the run's objects for bop/ and pictures/: run it in the "
                     "folder the shards ran in)");
  }
  EnsureWritableFolder(out, "--out");
  const FolderLock lock(out, "--out");
  nlohmann::json summary = MakeSummary(plan, rows);
  summary["config_hash"] = hash;
  summary["shard"] = "1/1";
  nlohmann::json manifest = manifests[0];
  const bool plots = manifest.contains("config") && manifest["config"].contains("output")
                         ? manifest["config"]["output"].value("plots", true)
                         : true;
  WriteRunFiles(out, rows, plan.sweep, summary, plots);
  WriteBopResults(out, experiment, catalog, rows);
  WriteScenePictures(out, experiment, catalog, rows);
  manifest["shard"] = "1/1";
  manifest["merged_from"] = folders;
  manifest["trials"] = rows.size();
  size_t test_cases = 0;
  for (const auto& m : manifests) test_cases += m.value("test_cases", size_t{0});
  manifest["test_cases"] = test_cases;
  manifest["merged_at"] = UtcNowIso8601();
  WriteFileAtomic(out + "/manifest.json", manifest.dump(2) + "\n");
  if (experiment.options.output.html) WriteHtmlOrWarn(out, experiment.options.output.gallery);
  if (!quiet) PrintSummaryTables(summary, out);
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
  std::cout << "\nDescriptor types and their options (entries of `descriptors`: "
               "{\"type\": T, \"label\": row name, ...options}):\n\n";
  for (const std::string& type : DescriptorNames())
    PrintFieldDocs(DescriptorOptionDocs(type, "descriptors." + type));
  std::cout << "\nPipelines without a descriptor (entries of `descriptors` too; the Scaling "
               "Series search options are pose.scaling_series):\n\n";
  for (const PipelineRegistration& pipeline : Pipelines())
    if (!pipeline.entry_type.empty())
      PrintFieldDocs(pipeline.option_docs("descriptors." + pipeline.entry_type));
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

// `evalrun report`'s options into `args`.
CLI::App* AddReportCommand(CLI::App* app, ReportArguments* args) {
  CLI::App* report = app->add_subcommand("report", "print a finished run's paper-style table");
  report->add_option("runs", args->runs, "results folder (or its summary.json); two with --compare")
      ->required();
  report->add_flag("--compare", args->compare,
                   "put two runs side by side: the second's values and their change");
  report->add_option("--format", args->format, "md | latex | csv | html");
  report->add_flag("--by-object", args->by_object,
                   "one column per object (after the sweep's): regrouped from trials.csv");
  report->add_flag("--confusion", args->confusion,
                   "per pipeline and condition, a confusion matrix: true x predicted object "
                   "(from trials.csv)");
  report->add_flag("--pairwise", args->pairwise,
                   "per condition, the matrix of Holm-adjusted McNemar p-values between the "
                   "pipelines (recognition and pose success)");
  report->add_flag("--robustness", args->robustness,
                   "a corruption-suite run's leaderboard: corruption errors (CE, mCE, RmCE) per "
                   "pipeline and corruption, relative to --reference (docs/corruptions.md)");
  report->add_option("--reference", args->reference,
                     "with --robustness or --html: the row the corruption errors are relative "
                     "to (default esf, else the first row)");
  report->add_flag("--html", args->html,
                   "write a self-contained HTML report (index.html and its gallery images) of the "
                   "run: tables, plots, confusions, failure gallery, every trial");
  report->add_option("--out", args->out, "with --html: its folder (default RUN/report)");
  report->add_option("--gallery", args->gallery,
                     "with --html: trials per pipeline in the failure gallery (default 8)");
  report->add_option("--intervals", args->intervals,
                     "how cells show their confidence intervals: pm (83.3 ±9.3, the default), "
                     "bounds (83.3 [74.0, 90.0]) or none");
  report->add_option("--layout", args->layout,
                     "auto (the default: a table per descriptor with two or more sweep axes, "
                     "the first axis (or the object) as rows), columns (every condition a "
                     "column) or grid");
  report->add_option(
      "--metric", args->metric,
      "recognition_rate, pose_success_rate, rot_err_deg[.mean|.median|.rmse], "
      "trans_err_mm[...], yaw_err_deg[...], yaw_within_30_rate, yaw_mirror_rate, loc_rate, "
      "localisation.winnr|winsz|int, add_mm[...], time_ms.feature|match|pose|render, "
      "or all");
  return report;
}

// `evalrun plan`'s options into `args`.
CLI::App* AddPlanCommand(CLI::App* app, PlanArguments* args) {
  CLI::App* plan = app->add_subcommand(
      "plan", "print a config's size, estimated time and the differences it can detect");
  plan->add_option("config", args->config, "experiment config (JSON or YAML)")->required();
  plan->add_option("--set", args->overrides, "override a config value: key.path=value");
  plan->add_option("--detect", args->detect,
                   "a difference of recognition rates to detect (0.05 = 5 points): the test "
                   "cases per condition it needs");
  plan->add_option(
      "--rate", args->rate,
      "the rate the difference is below (default: the earlier run's median, else 0.8)");
  plan->add_option("--power", args->power, "chance of detecting it (default 0.8)");
  plan->add_option("--from", args->from,
                   "an earlier run (folder or summary.json) for times and rates (default: the "
                   "config's results folder, when it has a summary)");
  plan->add_option("--threads", args->threads, "workers of the time estimate (0: one per core)");
  return plan;
}

int Main(int argc, char** argv) {
  ConfigureAllocatorForThroughput();
  // `evalrun CONFIG ...` is `evalrun run CONFIG ...`.
  std::vector<std::string> arguments(argv + 1, argv + argc);
  static const char* kSubcommands[] = {"run", "render", "report", "merge", "show", "list", "plan"};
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
  run->add_flag("--resume", run_args.resume,
                "continue the unfinished run in the results folder (its journal.jsonl)");
  run->add_option("--shard", run_args.shard,
                  "run only shard K of N (K/N): every N-th test case; `evalrun merge` joins them");
  run->add_option(
      "--cache", run_args.cache,
      "training-database cache folder (default: output.cache_folder or results/.cache)");
  run->add_flag("--no-cache", run_args.no_cache, "train without reading or writing the cache");
  run->add_option("--check", run_args.check,
                  "after the run, compare recognition and pose success rates with this baseline "
                  "summary.json: exit 1 if one fell by more than --tolerance");
  run->add_option("--tolerance", run_args.tolerance,
                  "largest allowed drop of a rate for --check, as a fraction (default 0.02)");
  run->add_option("--junit", run_args.junit,
                  "with --check: also write the comparison as JUnit XML (one test case per row "
                  "and rate) for GitLab, Jenkins or GitHub");
  run->add_option("--summary-md", run_args.summary_md,
                  "with --check: also write a short Markdown summary of the comparison");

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
  render->add_flag("--corruption-grid", render_args.corruption_grid,
                   "also write OUT/corruptions.png: the view under every corruption of the suite "
                   "at severities 1-5 (docs/corruptions.md)");

  ReportArguments report_args;
  CLI::App* report = AddReportCommand(&app, &report_args);
  PlanArguments plan_args;
  CLI::App* plan = AddPlanCommand(&app, &plan_args);

  std::vector<std::string> merge_folders;
  std::string merge_out;
  bool merge_quiet = false;
  CLI::App* merge = app.add_subcommand("merge", "join the results of --shard K/N runs");
  merge->add_option("folders", merge_folders, "the shards' results folders")->required();
  merge->add_option("--out", merge_out, "folder for the merged results")->required();
  merge->add_flag("--quiet", merge_quiet, "do not print the summary tables");

  std::string show_folder, show_out;
  long long show_trial = -1;
  CLI::App* show = app.add_subcommand(
      "show", "re-create the view one trial of a finished run saw, with its poses drawn over it");
  show->add_option("folder", show_folder, "the run's results folder")->required();
  show->add_option("trial", show_trial, "the trial (trials.csv's trial column)")->required();
  show->add_option("--out", show_out, "output folder (default FOLDER/show/TRIAL)");

  std::string list_what, list_dataset;
  CLI::App* list = app.add_subcommand(
      "list", "list config options, a dataset's objects or the corruption suite");
  list->add_option("what", list_what,
                   "options | objects | corruptions (the corruption suite's table, Markdown)")
      ->required()
      ->check(CLI::IsMember({"options", "objects", "corruptions"}));
  list->add_option("--dataset", list_dataset, "dataset manifest (for objects)");

  try {
    app.parse(arguments);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::fprintf(stderr, "error: command line: %s (see evalrun --help)\n", e.what());
    return kExitBadInput;
  }
  if (run->parsed()) {
    if (run_args.quiet) SetLogLevel(LogLevel::kWarning);
    return Run(run_args, JoinArguments(argc, argv));
  }
  if (render->parsed()) return Render(render_args);
  if (report->parsed()) return Report(report_args);
  if (merge->parsed()) return Merge(merge_folders, merge_out, merge_quiet);
  if (plan->parsed()) return Plan(plan_args);
  if (show->parsed()) return Show(show_folder, show_trial, show_out);
  if (list_what == "options") {
    PrintOptionDocs();
    return kExitOk;
  }
  if (list_what == "corruptions") {
    std::fputs(CorruptionSuiteMarkdown().c_str(), stdout);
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
