#pragma once

#include <string>

#include "report/manifest.h"
#include "runner/catalog_run.h"

namespace evalrun {

// The per-object summary table of a catalog run (what `evalrun CONFIG` prints).
std::string CatalogSummaryMarkdown(const CatalogRunResult& result);

// Writes manifest.json, views.csv (one row per rendered view), catalog.json and catalog.md
// into `folder`, each atomically.
void WriteCatalogReport(const Experiment& experiment, const RunContext& context,
                        const CatalogRunResult& result, const std::string& folder);

}  // namespace evalrun
