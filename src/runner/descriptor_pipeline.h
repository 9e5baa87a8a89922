#pragma once

// The global-descriptor pipeline (ESF, GRSD, OUR-CVFH, VFH, CVFH, VCSH, the VOSCH family, ...):
// describe the object's points, rank the objects by nearest-neighbour search or a classifier
// over the training database, take the initial pose from the matched training view (its
// rotation on the observed centroid, the SGURF alignment, a Scaling Series search or the yaw
// vote), refine it by ICP from one or more starts, verify it (inlier fraction, and render and
// compare), optionally search the pose by rendering (pose.render_refine).
//
// The image-search pipeline (image_search_pipeline.cc) is this one with the CCH paper's window
// search between matching and the pose (the Localise step).

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "match/classifier.h"
#include "match/matcher.h"
#include "runner/pipeline.h"
#include "runner/training.h"

namespace evalrun {

class DescriptorPipeline : public Pipeline {
 public:
  explicit DescriptorPipeline(const PipelineContext& context) : context_(context) {}

  PipelineNeeds needs() const override;
  void RequestTraining(TrainingStore* store) const override;
  TrainInfo Train(TrainingStore* store) override;
  TrialOutcome Run(const TrialInput& input) const override;

 protected:
  // What matching found: the matched training view, and the time a classifier's pose search
  // took (charged to the pose stage).
  struct Matched {
    Match best;
    EntryLabel label;
    double pose_search_ms = 0;
  };

  // Between matching and the pose: returns the histogram the yaw vote compares (the query's
  // first by default) after whatever the pipeline measures of the image (outcome->image,
  // feature time). Throws DescriptorError to fail the trial.
  virtual std::vector<float> Localise(const TrialInput& input, const Signature& signature,
                                      const Matched& matched, TrialOutcome* outcome) const;

  const PipelineContext& context() const { return context_; }
  const TrainedDescriptor& trained() const { return *trained_; }
  const DescriptorEntry& entry() const { return context_.descriptor_entry(); }

 private:
  const Signature& Describe(const TrialInput& input, TrialOutcome* outcome) const;
  Matched Match(const TrialInput& input, const Signature& signature, TrialOutcome* outcome) const;
  void EstimatePose(const TrialInput& input, const Signature& signature, const Matched& matched,
                    const std::vector<float>& yaw_query, TrialOutcome* outcome) const;

  PipelineContext context_;
  std::shared_ptr<const TrainedDescriptor> trained_;
  std::shared_ptr<const Matcher> matcher_;
  std::shared_ptr<const Classifier> classifier_;  // null: nearest neighbour ranks the objects
};

// The registration of a pipeline built on DescriptorPipeline: a descriptor selects it
// (SelectPipeline), not an entry type.
template <class P>
PipelineRegistration DescriptorBasedRegistration(std::string name) {
  PipelineRegistration registration;
  registration.name = std::move(name);
  registration.create = [](const PipelineContext& context) -> std::unique_ptr<Pipeline> {
    return std::make_unique<P>(context);
  };
  return registration;
}

// The registry entries (pipeline_registry.cc).
PipelineRegistration DescriptorPipelineRegistration();
PipelineRegistration ImageSearchPipelineRegistration();

}  // namespace evalrun
