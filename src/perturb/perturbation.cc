#include "perturb/perturbation.h"

#include <map>
#include <utility>

#include "perturb/fast_random.h"
#include "util/error.h"

namespace evalrun {

namespace {

// The stream of item `index` from the number a chain drew for this call.
Rng ItemRng(uint64_t base, size_t index) {
  return Rng(perturb_internal::Mix64(base + 0x9e3779b97f4a7c15ULL * (index + 1)));
}

}  // namespace

PerturbationChain::PerturbationChain(std::vector<std::unique_ptr<Perturbation>> items)
    : items_(std::move(items)) {
  std::map<std::string, int> seen;
  for (const auto& item : items_) {
    EVALRUN_CHECK(item != nullptr, "PerturbationChain: null perturbation");
    const std::string type(item->name());
    const int occurrence = ++seen[type];
    prefixes_.push_back(occurrence == 1 ? type + "."
                                        : type + "#" + std::to_string(occurrence) + ".");
  }
}

void PerturbationChain::BeforeRender(RenderSetup* setup, PerturbationRecord* record,
                                     Rng& rng) const {
  EVALRUN_CHECK(setup != nullptr && record != nullptr, "PerturbationChain: null argument");
  const uint64_t base = rng();
  for (size_t i = 0; i < items_.size(); ++i) {
    Rng item_rng = ItemRng(base, i);
    record->prefix = prefixes_[i];
    items_[i]->BeforeRender(setup, record, item_rng);
  }
  record->prefix.clear();
}

void PerturbationChain::Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const {
  EVALRUN_CHECK(view != nullptr && record != nullptr, "PerturbationChain: null argument");
  const uint64_t base = rng();
  for (size_t i = 0; i < items_.size(); ++i) {
    Rng item_rng = ItemRng(base, i);
    record->prefix = prefixes_[i];
    items_[i]->Apply(view, record, item_rng);
  }
  record->prefix.clear();
}

void PerturbationChain::Apply(const RenderedView& rendered, RenderedView* out,
                              PerturbationRecord* record, Rng& rng) const {
  EVALRUN_CHECK(out != &rendered, "PerturbationChain::Apply: copy into itself");
  // assign() keeps out's allocations, so a reused output view costs no page faults.
  out->intrinsics = rendered.intrinsics;
  out->rgb.assign(rendered.rgb.begin(), rendered.rgb.end());
  out->depth.assign(rendered.depth.begin(), rendered.depth.end());
  out->mask.assign(rendered.mask.begin(), rendered.mask.end());
  out->cam_from_model = rendered.cam_from_model;
  out->object_id = rendered.object_id;
  out->x_begin = rendered.x_begin;
  out->x_end = rendered.x_end;
  out->y_begin = rendered.y_begin;
  out->y_end = rendered.y_end;
  Apply(out, record, rng);
}

bool PerturbationChain::ChangesRenderSetup() const {
  for (const auto& item : items_)
    if (item->ChangesRenderSetup()) return true;
  return false;
}

nlohmann::json PerturbationChain::ToJson() const {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& item : items_) list.push_back(item->ToJson());
  return list;
}

}  // namespace evalrun
