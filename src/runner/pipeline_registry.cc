// The registry of pipelines: one line per pipeline type.

#include "descriptors/image_search.h"
#include "runner/descriptor_pipeline.h"
#include "runner/pipeline.h"
#include "runner/scaling_series_pipeline.h"
#include "util/error.h"

namespace evalrun {

const std::vector<PipelineRegistration>& Pipelines() {
  static const std::vector<PipelineRegistration> registry = {
      DescriptorPipelineRegistration(),
      ImageSearchPipelineRegistration(),
      ScalingSeriesPipelineRegistration(),
  };
  return registry;
}

const PipelineRegistration* FindPipeline(const std::string& name) {
  for (const PipelineRegistration& registration : Pipelines())
    if (registration.name == name) return &registration;
  return nullptr;
}

const PipelineRegistration* FindPipelineByEntryType(const std::string& type) {
  for (const PipelineRegistration& registration : Pipelines())
    if (!registration.entry_type.empty() && registration.entry_type == type) return &registration;
  return nullptr;
}

std::string SelectPipeline(const Descriptor& descriptor) {
  return descriptor.image_search() != nullptr ? "image_search" : "descriptor";
}

std::unique_ptr<Pipeline> CreatePipeline(const PipelineContext& context) {
  const std::string& name = context.descriptor_entry().pipeline;
  const PipelineRegistration* registration = FindPipeline(name);
  EVALRUN_CHECK(registration != nullptr, "an entry of an unregistered pipeline: " + name);
  return registration->create(context);
}

}  // namespace evalrun
