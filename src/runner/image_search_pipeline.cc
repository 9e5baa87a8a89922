// The image-search pipeline (CCH and X-Y colour histograms; Ekvall, Hoffmann and Kragic, IROS
// 2003): the descriptor pipeline with the paper's window search over the whole test image
// between matching and the pose. The search for the test object is scored as the paper's
// Table I (loc, winnr, winsz, int); with pose.initial "yaw_vote" the yaw vote describes a window
// of the object predicted (localisation.yaw_query), which is the same search when the
// prediction is right. Selected for every descriptor that offers Descriptor::image_search().

#include <optional>
#include <string>
#include <vector>

#include "runner/descriptor_pipeline.h"
#include "runner/image_trials.h"

namespace evalrun {
namespace {

class ImageSearchPipeline : public DescriptorPipeline {
 public:
  using DescriptorPipeline::DescriptorPipeline;

 protected:
  std::vector<float> Localise(const TrialInput& input, const Signature& signature,
                              const Matched& matched, TrialOutcome* outcome) const override;
};

std::vector<float> ImageSearchPipeline::Localise(const TrialInput& input,
                                                 const Signature& signature, const Matched& matched,
                                                 TrialOutcome* outcome) const {
  std::vector<float> yaw_query = signature.histograms.front();
  const LocalisationOptions& options = context().options().localisation;
  const RenderedView* view = input.observation->view;
  // Not in scenes: Table I scores the search against the object's mask, which a cluster of a
  // real capture does not have.
  const size_t truth = input.true_object;
  if (!options.enabled || view == nullptr || input.scene || truth == TrialInput::kNoObject)
    return yaw_query;
  const Catalog& catalog = *context().catalog;
  const Descriptor& descriptor = *trained().descriptor;
  const Database& database = *trained().database;
  const std::optional<LocalisationOutcome> found = LocaliseObject(
      descriptor, database, static_cast<int32_t>(truth), catalog.objects[truth].id, *view, options);
  if (!found) return yaw_query;
  outcome->image.loc = found->score.located ? 1 : 0;
  outcome->image.winnr = found->score.window_rank;
  outcome->image.winsz = found->score.window_size;
  outcome->image.integrity = found->score.integrity;
  outcome->feature_ms += found->ms;
  using YawQuery = LocalisationOptions::YawQuery;
  if (entry().pose.initial != InitialPoseMethod::kYawVote || options.yaw_query == YawQuery::kMask)
    return yaw_query;
  const size_t predicted = static_cast<size_t>(matched.label.object);
  const std::string& predicted_id = catalog.objects[predicted].id;
  std::optional<LocalisationOutcome> search = found;
  if (predicted != truth) {
    search =
        LocaliseObject(descriptor, database, matched.label.object, predicted_id, *view, options);
    outcome->feature_ms += search->ms;
  }
  const std::optional<PixelRect>& window =
      options.yaw_query == YawQuery::kPeakWindow ? search->peak_window : search->top_window;
  std::optional<std::vector<float>> cut;
  if (window && options.yaw_query == YawQuery::kDepthWindow) {
    // The predicted object's bounding radius about its centre: its depth extent.
    cut = DepthWindowSignatureFor(descriptor, *view, *window, *search->peak_window,
                                  context().models->axes[predicted].radius);
  }
  if (cut) return std::move(*cut);
  if (window) return WindowSignatureFor(descriptor, *view, *window, predicted_id);
  return yaw_query;
}

}  // namespace

PipelineRegistration ImageSearchPipelineRegistration() {
  return DescriptorBasedRegistration<ImageSearchPipeline>("image_search");
}

}  // namespace evalrun
