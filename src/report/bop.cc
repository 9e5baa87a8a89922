#include "report/bop.h"

#include <charconv>
#include <cmath>
#include <iterator>
#include <map>
#include <string_view>
#include <system_error>
#include <utility>

#include <fmt/format.h>

#include "util/error.h"
#include "util/files.h"

namespace evalrun {
namespace {

// A rotation this far from orthonormal is a bug upstream, not rounding (doubles give 1e-15).
constexpr double kWriteRotationTolerance = 1e-6;
// Printed with 9 digits, a rotation reads back orthonormal to about 1e-8; other tools print
// fewer (bop_toolkit's own converters 6-8), so reading is looser.
constexpr double kReadRotationTolerance = 1e-3;

// bop_toolkit's check_consistent_timings: one image's times may differ by this much.
constexpr double kSameTimeTolerance = 1e-3;  // seconds

double Orthogonality(const Eigen::Matrix3d& r) {
  return (r.transpose() * r - Eigen::Matrix3d::Identity()).norm();
}

std::vector<std::string_view> Split(std::string_view text, char separator) {
  std::vector<std::string_view> parts;
  size_t start = 0;
  while (true) {
    const size_t end = text.find(separator, start);
    parts.push_back(text.substr(start, end == std::string_view::npos ? end : end - start));
    if (end == std::string_view::npos) return parts;
    start = end + 1;
  }
}

std::string_view TrimSpaces(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

// Whitespace-separated tokens (BOP's R and t fields; several spaces are fine).
std::vector<std::string_view> Tokens(std::string_view field) {
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < field.size()) {
    while (i < field.size() && (field[i] == ' ' || field[i] == '\t')) ++i;
    const size_t start = i;
    while (i < field.size() && field[i] != ' ' && field[i] != '\t') ++i;
    if (i > start) tokens.push_back(field.substr(start, i - start));
  }
  return tokens;
}

class RowParser {
 public:
  RowParser(const std::string& file, int line) : file_(file), line_(line) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& message) const {
    throw InputError(fmt::format("{}: line {}: {}: {}", file_, line_, field, message));
  }

  double Number(std::string_view token, const std::string& field) const {
    token = TrimSpaces(token);
    double value = 0;
    const char* begin = token.data();
    const char* end = token.data() + token.size();
    if (!token.empty() && *begin == '+') ++begin;  // from_chars does not take a leading '+'
    const auto [ptr, ec] = std::from_chars(begin, end, value);
    if (token.empty() || ec != std::errc() || ptr != end || !std::isfinite(value))
      Fail(field, fmt::format("expected a number, found \"{}\"", token));
    return value;
  }

  int Id(std::string_view token, const std::string& field) const {
    token = TrimSpaces(token);
    int value = 0;
    const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (token.empty() || ec != std::errc() || ptr != token.data() + token.size() || value < 0)
      Fail(field, fmt::format("expected a non-negative integer, found \"{}\"", token));
    return value;
  }

  std::vector<double> Numbers(std::string_view field_text, size_t count, const std::string& field,
                              const char* what) const {
    const std::vector<std::string_view> tokens = Tokens(field_text);
    if (tokens.size() != count)
      Fail(field, fmt::format("expected {} numbers separated by spaces ({}), found {}", count, what,
                              tokens.size()));
    std::vector<double> values;
    for (size_t i = 0; i < count; ++i)
      values.push_back(Number(tokens[i], fmt::format("{}[{}]", field, i)));
    return values;
  }

 private:
  const std::string& file_;
  int line_;
};

}  // namespace

std::string FormatBopCsv(const std::vector<BopEstimate>& estimates) {
  std::string out = std::string(kBopCsvHeader) + "\n";
  std::map<std::pair<int, int>, double> image_times;  // BOP rejects two times for one image
  for (size_t i = 0; i < estimates.size(); ++i) {
    const BopEstimate& e = estimates[i];
    const Eigen::Matrix3d& r = e.cam_from_model.rotation;
    const Eigen::Vector3d t_mm = e.cam_from_model.translation * 1000.0;
    EVALRUN_CHECK(e.scene_id >= 0 && e.im_id >= 0 && e.obj_id >= 0,
                  fmt::format("BOP estimate {}: negative id", i));
    EVALRUN_CHECK(std::isfinite(e.score) && r.allFinite() && t_mm.allFinite(),
                  fmt::format("BOP estimate {}: non-finite score or pose", i));
    EVALRUN_CHECK(Orthogonality(r) < kWriteRotationTolerance && r.determinant() > 0,
                  fmt::format("BOP estimate {}: R is not a rotation (|RtR - I| = {:.3g})", i,
                              Orthogonality(r)));
    EVALRUN_CHECK(std::isfinite(e.time_s) && (e.time_s >= 0 || e.time_s == -1),
                  fmt::format("BOP estimate {}: time {} is neither seconds nor -1", i, e.time_s));
    const auto [it, inserted] = image_times.emplace(std::make_pair(e.scene_id, e.im_id), e.time_s);
    EVALRUN_CHECK(inserted || std::abs(it->second - e.time_s) <= kSameTimeTolerance,
                  fmt::format("BOP estimate {}: scene {} image {} has times {} and {}; BOP "
                              "wants one time per image",
                              i, e.scene_id, e.im_id, it->second, e.time_s));
    fmt::format_to(std::back_inserter(out),
                   "{},{},{},{:.9g},{:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} "
                   "{:.9g},{:.9g} {:.9g} {:.9g},{:.9g}\n",
                   e.scene_id, e.im_id, e.obj_id, e.score, r(0, 0), r(0, 1), r(0, 2), r(1, 0),
                   r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2), t_mm.x(), t_mm.y(), t_mm.z(),
                   e.time_s);
  }
  return out;
}

void SumTimesPerImage(std::vector<BopEstimate>* estimates) {
  std::map<std::pair<int, int>, double> totals;
  for (const BopEstimate& e : *estimates) {
    const auto [it, inserted] = totals.emplace(std::make_pair(e.scene_id, e.im_id), e.time_s);
    if (inserted) continue;
    it->second = it->second < 0 || e.time_s < 0 ? -1.0 : it->second + e.time_s;
  }
  for (BopEstimate& e : *estimates) e.time_s = totals.at({e.scene_id, e.im_id});
}

void WriteBopCsv(const std::string& path, const std::vector<BopEstimate>& estimates) {
  WriteFileAtomic(path, FormatBopCsv(estimates));
}

std::vector<BopEstimate> ParseBopCsv(const std::string& text, const std::string& file_for_errors) {
  std::vector<BopEstimate> estimates;
  const std::vector<std::string_view> lines = Split(text, '\n');
  std::string_view header = lines.empty() ? std::string_view() : lines[0];
  if (!header.empty() && header.back() == '\r') header.remove_suffix(1);
  if (header != kBopCsvHeader) {
    throw InputError(fmt::format("{}: line 1: expected the BOP header \"{}\", found \"{}\"",
                                 file_for_errors, kBopCsvHeader, header));
  }
  for (size_t n = 1; n < lines.size(); ++n) {
    std::string_view line = lines[n];
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty() && n + 1 == lines.size()) break;  // the final newline
    const RowParser row(file_for_errors, static_cast<int>(n + 1));
    const std::vector<std::string_view> fields = Split(line, ',');
    if (fields.size() != 7)
      row.Fail("row",
               fmt::format("expected 7 fields ({}), found {}", kBopCsvHeader, fields.size()));
    BopEstimate e;
    e.scene_id = row.Id(fields[0], "scene_id");
    e.im_id = row.Id(fields[1], "im_id");
    e.obj_id = row.Id(fields[2], "obj_id");
    e.score = row.Number(fields[3], "score");
    const std::vector<double> r = row.Numbers(fields[4], 9, "R", "row-major rotation");
    const std::vector<double> t = row.Numbers(fields[5], 3, "t", "millimetres");
    e.time_s = row.Number(fields[6], "time");
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) e.cam_from_model.rotation(i, j) = r[3 * i + j];
      e.cam_from_model.translation[i] = t[i] / 1000.0;
    }
    const Eigen::Matrix3d& rotation = e.cam_from_model.rotation;
    if (Orthogonality(rotation) > kReadRotationTolerance || rotation.determinant() < 0) {
      row.Fail("R", fmt::format("expected a rotation (orthonormal, determinant +1), found "
                                "|RtR - I| = {:.3g}, determinant {:.3g}",
                                Orthogonality(rotation), rotation.determinant()));
    }
    if (e.time_s < 0 && e.time_s != -1)
      row.Fail("time", fmt::format("expected seconds or -1 (unknown), found {}", e.time_s));
    estimates.push_back(e);
  }
  return estimates;
}

std::vector<BopEstimate> ReadBopCsv(const std::string& path) {
  return ParseBopCsv(ReadFile(path), path);
}

}  // namespace evalrun
