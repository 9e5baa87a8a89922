#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "runner/experiment.h"

namespace evalrun {

// What made a run, for manifest.json (DESIGN.md "Output of a run").
struct RunContext {
  std::string command_line;
  int threads = 1;
  std::string start_time;  // ISO 8601 UTC
  std::string end_time;
};

// The manifest: resolved config, its hash, evalrun version, git revision, build type,
// compiler, host, threads, start/end time.
nlohmann::json MakeManifest(const Experiment& experiment, const RunContext& context);

}  // namespace evalrun
