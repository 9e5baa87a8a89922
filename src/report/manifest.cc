#include "report/manifest.h"

#include "config/fields.h"
#include "util/build_info.h"

namespace evalrun {

nlohmann::json MakeManifest(const Experiment& experiment, const RunContext& context) {
  const BuildInfo& build = GetBuildInfo();
  nlohmann::json manifest;
  manifest["experiment"] = experiment.options.name;
  manifest["config_path"] = experiment.config_path;
  manifest["config"] = WriteOptions(experiment.options);
  manifest["config_hash"] = experiment.hash;
  manifest["dataset_path"] = experiment.dataset_path;
  manifest["evalrun_version"] = build.version;
  manifest["git_revision"] = build.git_revision;
  manifest["build_type"] = build.build_type;
  manifest["compiler"] = build.compiler;
  manifest["host"] = HostName();
  manifest["threads"] = context.threads;
  manifest["command_line"] = context.command_line;
  manifest["start_time"] = context.start_time;
  manifest["end_time"] = context.end_time;
  return manifest;
}

}  // namespace evalrun
