#include "runner/journal.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "util/error.h"
#include "util/log.h"

namespace evalrun {

Journal::Journal(const std::string& path, const nlohmann::json& header,
                 const std::vector<std::string>& checked, bool resume,
                 std::map<int64_t, std::vector<TrialRow>>* finished)
    : path_(path), header_(header) {
  std::error_code ec;
  exists_ = std::filesystem::exists(path, ec);
  if (exists_ && !resume)
    throw InputError(path +
                     ": an unfinished run left this journal: pass --resume to continue it, "
                     "or delete it (or choose another --out) to start over");
  if (exists_) Read(checked, finished);
}

Journal::~Journal() {
  if (file_ != nullptr) std::fclose(file_);
}

void Journal::Open() {
  file_ = std::fopen(path_.c_str(), exists_ ? "ab" : "wb");
  if (file_ == nullptr) throw InputError(path_ + ": cannot write the journal");
  if (!exists_) Append(header_.dump());
  if (needs_newline_) std::fputc('\n', file_);  // after a line a kill cut short
}

void Journal::Record(int64_t test_case, const std::vector<TrialRow>& rows) {
  nlohmann::json line{{"test_case", test_case}, {"rows", nlohmann::json::array()}};
  for (const TrialRow& row : rows) line["rows"].push_back(row.ToJson());
  std::lock_guard<std::mutex> lock(mutex_);
  Append(line.dump());
}

void Journal::Append(const std::string& line) {
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() ||
      std::fputc('\n', file_) == EOF || std::fflush(file_) != 0)
    throw InputError(path_ + ": cannot append to the journal: " + std::strerror(errno) +
                     " (the test cases it holds are kept: free space and --resume)");
}

void Journal::Read(const std::vector<std::string>& checked,
                   std::map<int64_t, std::vector<TrialRow>>* finished) {
  std::ifstream in(path_);
  std::string line;
  if (!std::getline(in, line)) {  // empty: killed before the header; start afresh
    exists_ = false;
    return;
  }
  nlohmann::json found = nlohmann::json::parse(line, nullptr, false);
  for (const std::string& key : checked) {
    if (found.is_discarded() || !found.contains(key) || found[key] != header_[key])
      throw InputError(fmt::format(
          "{}: {}: expected {} (this run), found {}: the journal belongs to another run; "
          "choose another --out or delete it",
          path_, key, header_[key].dump(),
          found.is_discarded() || !found.contains(key) ? "none" : found[key].dump()));
  }
  size_t skipped = 0;
  while (std::getline(in, line)) {
    nlohmann::json entry = nlohmann::json::parse(line, nullptr, false);
    try {
      std::vector<TrialRow> rows;
      for (const auto& row : entry.at("rows")) rows.push_back(TrialRow::FromJson(row));
      (*finished)[entry.at("test_case").get<int64_t>()] = std::move(rows);
    } catch (const nlohmann::json::exception&) {
      ++skipped;  // the line a kill cut short: its test case runs again
    }
  }
  if (skipped > 0)
    Log(LogLevel::kWarning, "{}: {} incomplete line(s) ignored; those trials run again", path_,
        skipped);
  // A cut line has no newline: start appending on a fresh line.
  std::ifstream tail(path_, std::ios::binary | std::ios::ate);
  if (tail.tellg() > 0) {
    tail.seekg(-1, std::ios::end);
    if (tail.get() != '\n') needs_newline_ = true;
  }
}

}  // namespace evalrun
