#pragma once

// 6D pose estimates in the BOP Challenge results format (BOP 2019 onwards; Hodan et al.,
// bop_toolkit docs/bop_challenge_2019.md, "Format of results"), so evalrun's estimates can be
// scored by bop_toolkit's evaluators:
//
//   scene_id,im_id,obj_id,score,R,t,time
//   1,0,5,0.93,0.36 0.48 -0.8 -0.8 0.6 0 0.48 0.64 0.6,12.3 -45.6 789,0.21
//
// R is the 3x3 rotation of cam_from_model row-major, nine numbers separated by spaces in one
// field; t its translation in millimetres; time the seconds spent on the whole image (BOP
// wants the same value on every row of one image), -1 when unknown. bop_toolkit names the file
// METHOD_DATASET-SPLIT.csv (e.g. evalrun-vcsh_lmo-test.csv).

#include <string>
#include <vector>

#include "geometry/pose.h"

namespace evalrun {

// One estimate: object obj_id of image (scene_id, im_id) at cam_from_model, with a confidence.
struct BopEstimate {
  int scene_id = 0;
  int im_id = 0;
  int obj_id = 0;
  double score = 1;     // confidence, higher is better
  Pose cam_from_model;  // metres, as everywhere inside evalrun
  double time_s = -1;   // seconds for the whole image; -1: unknown
};

// The exact header line (without the newline) bop_toolkit expects.
inline constexpr const char* kBopCsvHeader = "scene_id,im_id,obj_id,score,R,t,time";

// The file's text: the header, then one row per estimate in the given order (numbers printed
// with 9 significant digits, enough for float-level round trips of R and of t in mm). Checks
// (std::logic_error: the caller built a bad estimate) negative ids, a non-finite score, time or
// pose, a rotation that is not one (|RtR - I| > 1e-6 or determinant < 0), a negative time
// other than -1, and two times for one image (more than bop_toolkit's 1 ms apart; see
// SumTimesPerImage).
std::string FormatBopCsv(const std::vector<BopEstimate>& estimates);

// Gives every estimate its image's total time: the sum over the estimates of that (scene_id,
// im_id), or -1 when any of them is -1. For pipelines timed per object, so an image with several
// objects meets BOP's one-time-per-image rule (bop_toolkit rejects the file otherwise).
void SumTimesPerImage(std::vector<BopEstimate>* estimates);

// Writes FormatBopCsv's text to `path` atomically (temporary file + rename).
void WriteBopCsv(const std::string& path, const std::vector<BopEstimate>& estimates);

// Parses a BOP results CSV (the exact header, then rows; "\r\n" line ends and a trailing empty
// line are accepted); t comes back in metres. Throws InputError "FILE: line N: field: expected
// ..., found ..." on a wrong header, a wrong field count, a non-number, R without 9 or t
// without 3 numbers, or an R that is not a rotation. `file_for_errors` names the text's source.
std::vector<BopEstimate> ParseBopCsv(const std::string& text, const std::string& file_for_errors);

// ParseBopCsv of the file's contents.
std::vector<BopEstimate> ReadBopCsv(const std::string& path);

}  // namespace evalrun
