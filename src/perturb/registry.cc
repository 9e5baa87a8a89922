// The perturbation registry: type name -> options reader and factory, in canonical order.

#include <algorithm>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "config/fields.h"
#include "perturb/background.h"
#include "perturb/blur.h"
#include "perturb/clutter.h"
#include "perturb/colour_adjust.h"
#include "perturb/corruption.h"
#include "perturb/depth_noise.h"
#include "perturb/distance.h"
#include "perturb/flying_pixels.h"
#include "perturb/holes.h"
#include "perturb/illumination.h"
#include "perturb/jpeg.h"
#include "perturb/kinect_noise.h"
#include "perturb/lighting.h"
#include "perturb/motion_blur.h"
#include "perturb/occlusion.h"
#include "perturb/outliers.h"
#include "perturb/perturbation.h"
#include "perturb/resolution.h"
#include "perturb/rgb_noise.h"
#include "util/error.h"

namespace evalrun {

namespace {

struct Entry {
  std::string type;
  std::string doc;
  std::function<std::unique_ptr<Perturbation>(const Document&, const nlohmann::json&,
                                              const std::string&)>
      create;
  std::function<std::vector<FieldDoc>(const std::string&)> document;
};

template <class P>
Entry MakeEntry(const char* doc) {
  using Options = typename P::Options;
  Entry entry;
  entry.type = P::kType;
  entry.doc = doc;
  entry.create = [](const Document& document, const nlohmann::json& node,
                    const std::string& key_path) -> std::unique_ptr<Perturbation> {
    TypedOptions<Options> typed;
    ReadOptions(document, node, key_path, &typed);
    return std::make_unique<P>(typed.options);
  };
  entry.document = [](const std::string& prefix) { return DocumentOptions<Options>(prefix); };
  return entry;
}

const std::vector<Entry>& Entries() {
  static const std::vector<Entry>* entries = new std::vector<Entry>{
      MakeEntry<NoPerturbation>("the identity (a baseline condition)"),
      MakeEntry<Distance>("camera distance to the model origin, before rendering"),
      MakeEntry<LightDirection>("direction of the directional lights, before rendering"),
      MakeEntry<AmbientRatio>("ambient share of the light, before rendering"),
      MakeEntry<ColourTemperature>("blackbody colour of the lights, fixed white balance"),
      MakeEntry<Occlusion>("an occluder hiding a fraction of the object"),
      MakeEntry<Clutter>("distractor spheres and boxes around the object (look-alike colour)"),
      MakeEntry<Background>("random colour blocks behind the object in the colour image"),
      MakeEntry<Blur>("Gaussian blur of the colour image"),
      MakeEntry<MotionBlur>("motion blur of the colour image along a line"),
      MakeEntry<Resolution>("integer down-sampling, intrinsics changed to match"),
      MakeEntry<DepthNoise>("Gaussian depth noise (VOSCH)"),
      MakeEntry<KinectNoise>("Kinect v1 depth noise model (Nguyen et al. 2012)"),
      MakeEntry<Holes>("blobs of lost depth (local dropout)"),
      MakeEntry<FlyingPixels>("mixed depths along depth discontinuities"),
      MakeEntry<Outliers>("spurious depth returns in front of and behind the object"),
      MakeEntry<Illumination>("light level in lux seen by a fixed-exposure camera (VCSH)"),
      MakeEntry<Gain>("display-space gain"),
      MakeEntry<Gamma>("display-space gamma"),
      MakeEntry<HueShift>("HSV hue rotation"),
      MakeEntry<RgbNoise>("Gaussian and salt-and-pepper colour noise"),
      MakeEntry<Jpeg>("JPEG compression of the colour image"),
      MakeEntry<Corruption>("one corruption of the suite at a severity (docs/corruptions.md)"),
  };
  return *entries;
}

std::string KnownTypesList() {
  std::string names;
  for (const Entry& entry : Entries()) names += (names.empty() ? "" : ", ") + entry.type;
  return names;
}

const Entry* FindEntry(const std::string& type) {
  for (const Entry& entry : Entries())
    if (entry.type == type) return &entry;
  return nullptr;
}

}  // namespace

const std::vector<std::string>& PerturbationTypes() {
  static const std::vector<std::string>* types = [] {
    auto* names = new std::vector<std::string>;
    for (const Entry& entry : Entries()) names->push_back(entry.type);
    return names;
  }();
  return *types;
}

std::unique_ptr<Perturbation> CreatePerturbation(const Document& document,
                                                 const nlohmann::json& node,
                                                 const std::string& key_path) {
  const FieldReader reader(document, node, key_path);  // rejects a non-object
  const std::string type_path = JoinKey(key_path, "type");
  const auto type = node.find("type");
  if (type == node.end()) {
    reader.FailMessage(type_path, "missing; expected one of " + KnownTypesList());
  }
  const Entry* entry = type->is_string() ? FindEntry(type->get<std::string>()) : nullptr;
  if (entry == nullptr) reader.Fail(type_path, "expected one of " + KnownTypesList(), *type);
  return entry->create(document, node, key_path);
}

PerturbationChain CreatePerturbationChain(const Document& document, const nlohmann::json& node,
                                          const std::string& key_path) {
  std::vector<std::unique_ptr<Perturbation>> items;
  if (node.is_null()) return PerturbationChain();
  if (node.is_object()) {
    items.push_back(CreatePerturbation(document, node, key_path));
  } else if (node.is_array()) {
    for (size_t i = 0; i < node.size(); ++i)
      items.push_back(
          CreatePerturbation(document, node[i], key_path + "[" + std::to_string(i) + "]"));
  } else {
    throw InputError(document.OriginOf(key_path) + ": " + key_path +
                     ": expected a list of perturbations, found " + DescribeJson(node));
  }
  return PerturbationChain(std::move(items));
}

PerturbationChain CreatePerturbationChain(const nlohmann::json& node, const std::string& key_path) {
  Document document;
  document.path = "(inline)";
  return CreatePerturbationChain(document, node, key_path);
}

void SetChainParameter(nlohmann::json* chain, const std::string& type_dot_param,
                       const nlohmann::json& value) {
  const size_t dot = type_dot_param.find('.');
  const std::string where = "perturb." + type_dot_param;
  if (dot == std::string::npos || dot == 0 || dot + 1 == type_dot_param.size()) {
    throw InputError(where + ": expected perturb.<type>.<parameter>");
  }
  const std::string type = type_dot_param.substr(0, dot);
  const std::string param = type_dot_param.substr(dot + 1);
  const std::vector<std::string>& types = PerturbationTypes();
  const auto rank = std::find(types.begin(), types.end(), type);
  if (rank == types.end()) {
    throw InputError(where + ": unknown perturbation type \"" + type +
                     "\" (known: " + KnownTypesList() + ")");
  }
  if (chain->is_null()) *chain = nlohmann::json::array();
  if (chain->is_object()) *chain = nlohmann::json::array({*chain});
  if (!chain->is_array()) {
    throw InputError(where + ": the chain is not a list of perturbations but " +
                     DescribeJson(*chain));
  }
  nlohmann::json* found = nullptr;
  size_t insert_at = chain->size();
  for (size_t i = 0; i < chain->size(); ++i) {
    nlohmann::json& item = (*chain)[i];
    const std::string item_type =
        item.is_object() && item.contains("type") && item["type"].is_string()
            ? item["type"].get<std::string>()
            : "";
    if (item_type == type) {
      if (found != nullptr) {
        throw InputError(where + ": the chain has more than one " + type + "; set perturb[i]." +
                         param + " instead");
      }
      found = &item;
    }
    const auto item_rank = std::find(types.begin(), types.end(), item_type);
    if (insert_at == chain->size() && item_rank != types.end() && item_rank > rank) insert_at = i;
  }
  if (found != nullptr) {
    (*found)[param] = value;
    return;
  }
  chain->insert(chain->begin() + static_cast<std::ptrdiff_t>(insert_at),
                nlohmann::json{{"type", type}, {param, value}});
}

std::vector<FieldDoc> DocumentPerturbations() {
  std::vector<FieldDoc> rows;
  for (const Entry& entry : Entries()) {
    const std::string prefix = "perturb." + entry.type;
    rows.push_back({prefix, "object", "", entry.doc});
    for (FieldDoc& row : entry.document(prefix)) rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace evalrun
