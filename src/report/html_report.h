#pragma once

// `evalrun report DIR --html`: a finished run as one self-contained, offline HTML page
// (report/index.html, inline CSS and script, no network; opens as file://) and its gallery
// images: the run's context, the summary tables (sortable, intervals, significance marks), the
// plots, per pipeline the confusion matrices and per-object rates, a failure gallery, and every
// trial in a filterable, paged table; for a corruption-suite run, its leaderboard and severity
// curves in place of the plots.

#include <cstddef>
#include <string>

#include "report/gallery.h"
#include "report/summary_tables.h"

namespace evalrun {

struct HtmlReportOptions {
  GalleryOptions gallery;
  TableOptions tables;
  // A corruption-suite run's reference pipeline (empty: DefaultReference).
  std::string reference;
};

struct HtmlReportResult {
  std::string index;  // the path of index.html
  size_t html_bytes = 0;
  size_t image_bytes = 0, images = 0;
  size_t trials = 0;
  std::string gallery_note;  // why some gallery trials have no images ("" when all have)
};

// Reads `results_folder`'s manifest.json, summary.json and trials.csv and writes
// `out_folder`/index.html and `out_folder`/images/ (the gallery's thumbnails, re-created from
// the manifest: call it from the folder the run was started in). InputError naming the file
// when one of them cannot be read; the page itself is written atomically.
HtmlReportResult WriteHtmlReport(const std::string& results_folder, const std::string& out_folder,
                                 const HtmlReportOptions& options);

}  // namespace evalrun
