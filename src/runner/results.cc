#include "runner/results.h"

#include <cmath>
#include <limits>
#include <string>

#include <Eigen/SVD>

#include "runner/scene_source.h"

namespace evalrun {
namespace {

constexpr std::pair<TrialStatus, std::string_view> kStatusNames[] = {
    {TrialStatus::kOk, "ok"},
    {TrialStatus::kFailed, "failed"},
    {TrialStatus::kRejected, "rejected"},
    {TrialStatus::kRefineFailed, "refine_failed"},
    {TrialStatus::kNotFound, "not_found"},
    {TrialStatus::kUnscored, "unscored"},
};

// JSON has no NaN or infinity: NaN is null, infinities are the strings "inf" and "-inf" (the
// yaw vote's confidence is infinite when the vote has one mode).
nlohmann::json Number(double value) {
  if (std::isnan(value)) return nullptr;
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return value;
}

double NumberFrom(const nlohmann::json& j) {
  if (j.is_null()) return TrialRow::kNaN;
  if (j.is_string()) {
    const std::string text = j.get<std::string>();
    if (text == "inf") return std::numeric_limits<double>::infinity();
    if (text == "-inf") return -std::numeric_limits<double>::infinity();
    throw nlohmann::json::type_error::create(302, "expected a number, found \"" + text + "\"", &j);
  }
  return j.get<double>();
}

// TrialRow::VisitColumns into a JSON object.
class JsonWriter {
 public:
  explicit JsonWriter(nlohmann::json* out) : out_(*out) {}
  void operator()(const char* name, double value) { out_[name] = Number(value); }
  void operator()(const char* name, TrialStatus value) {
    out_[name] = std::string(StatusName(value));
  }
  template <class T>
  void operator()(const char* name, const T& value) {
    out_[name] = value;
  }
  void JsonOnly(const char* name, bool value) { out_[name] = value; }
  void Condition(const std::vector<nlohmann::json>& values) { out_["condition"] = values; }
  void Extras(const std::map<std::string, double>& extras) {
    nlohmann::json named = nlohmann::json::object();
    for (const auto& [name, value] : extras) named[name] = Number(value);
    out_["extras"] = std::move(named);
  }

 private:
  nlohmann::json& out_;
};

// TrialRow::VisitColumns from a JSON object (throws nlohmann::json::exception).
class JsonReader {
 public:
  explicit JsonReader(const nlohmann::json& in) : in_(in) {}
  void operator()(const char* name, double& value) { value = NumberFrom(in_.at(name)); }
  void operator()(const char* name, TrialStatus& value) {
    const std::string text = in_.at(name).get<std::string>();
    const std::optional<TrialStatus> status = ParseStatus(text);
    if (!status)
      throw nlohmann::json::type_error::create(302, "expected a status, found \"" + text + "\"",
                                               &in_);
    value = *status;
  }
  template <class T>
  void operator()(const char* name, T& value) {
    value = in_.at(name).get<T>();
  }
  void JsonOnly(const char* name, bool& value) { value = in_.at(name).get<bool>(); }
  void Condition(std::vector<nlohmann::json>& values) {
    values = in_.at("condition").get<std::vector<nlohmann::json>>();
  }
  void Extras(std::map<std::string, double>& extras) {
    extras.clear();
    const auto found = in_.find("extras");
    if (found == in_.end()) return;
    for (auto it = found->begin(); it != found->end(); ++it) extras[it.key()] = NumberFrom(*it);
  }

 private:
  const nlohmann::json& in_;
};

}  // namespace

std::string_view StatusName(TrialStatus status) {
  for (const auto& [value, name] : kStatusNames)
    if (value == status) return name;
  return "?";
}

std::optional<TrialStatus> ParseStatus(std::string_view name) {
  for (const auto& [value, known] : kStatusNames)
    if (known == name) return value;
  return std::nullopt;
}

TrialScore TrialRow::Score() const {
  TrialScore score = status == TrialStatus::kFailed || status == TrialStatus::kRejected
                         ? FailedTrial()
                         : TrialScore{};
  score.instance = object != kNoObjectInScene;
  if (score.failed) return score;
  score.rank = rank;
  score.correct = correct;
  score.pose_ok = pose_ok;
  if (!std::isnan(rot_err_deg)) {
    PoseErrors errors;
    errors.rot_err_deg = rot_err_deg;
    errors.trans_err_mm = trans_err_mm;
    errors.yaw_err_deg = yaw_err_deg;
    errors.add_mm = add_mm;
    errors.adds_mm = adds_mm;
    errors.bop_mssd = bop_mssd;
    errors.bop_mspd = bop_mspd;
    score.errors = errors;
  }
  return score;
}

void TrialRow::SetEstimatedPose(const Pose& cam_from_model) {
  est_pose.clear();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) est_pose.push_back(cam_from_model.rotation(r, c));
  for (int r = 0; r < 3; ++r) est_pose.push_back(cam_from_model.translation(r));
}

std::optional<Pose> TrialRow::EstimatedPose() const {
  if (est_pose.size() != 12) return std::nullopt;
  Eigen::Matrix3d r;
  for (int i = 0; i < 9; ++i) r(i / 3, i % 3) = est_pose[static_cast<size_t>(i)];
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return Pose(svd.matrixU() * svd.matrixV().transpose(),
              Eigen::Vector3d(est_pose[9], est_pose[10], est_pose[11]));
}

nlohmann::json TrialRow::ToJson() const {
  nlohmann::json j = nlohmann::json::object();
  JsonWriter writer(&j);
  VisitColumns(*this, writer);
  return j;
}

TrialRow TrialRow::FromJson(const nlohmann::json& j) {
  TrialRow row;
  JsonReader reader(j);
  VisitColumns(row, reader);
  return row;
}

}  // namespace evalrun
