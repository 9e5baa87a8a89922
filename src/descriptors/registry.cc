#include <functional>
#include <string>
#include <vector>

#include "config/fields.h"
#include "descriptors/c3hlac.h"
#include "descriptors/cch.h"
#include "descriptors/cvfh.h"
#include "descriptors/descriptor.h"
#include "descriptors/esf.h"
#include "descriptors/grsd.h"
#include "descriptors/grsd2.h"
#include "descriptors/ourcvfh.h"
#include "descriptors/vcsh.h"
#include "descriptors/vfh.h"
#include "descriptors/vosch.h"
#include "descriptors/xy_histogram.h"
#include "util/error.h"

namespace evalrun {
namespace {

struct Entry {
  const char* name;
  std::function<std::unique_ptr<Descriptor>(const nlohmann::json&, const std::string&,
                                            const Document&)>
      create;
  std::function<std::vector<FieldDoc>(const std::string&)> docs;
};

template <typename Options>
Entry MakeEntry(const char* name, std::unique_ptr<Descriptor> (*factory)(const Options&)) {
  return Entry{
      name,
      [factory](const nlohmann::json& spec, const std::string& key_path, const Document& document) {
        TypedOptions<Options> parsed;
        ReadOptions(document, spec, key_path, &parsed);
        return factory(parsed.options);
      },
      [](const std::string& prefix) { return DocumentOptions<Options>(prefix); }};
}

// Sorted by name.
const std::vector<Entry>& Registry() {
  static const std::vector<Entry> entries = {
      MakeEntry<C3HlacOptions>("c3hlac", &CreateC3Hlac),
      MakeEntry<CchOptions>("cch", &CreateCch),
      MakeEntry<ConvoschOptions>("convosch", &CreateConvosch),
      MakeEntry<CvfhOptions>("cvfh", &CreateCvfh),
      MakeEntry<EsfOptions>("esf", &CreateEsf),
      MakeEntry<GrsdOptions>("grsd", &CreateGrsd),
      MakeEntry<Grsd2Options>("grsd2", &CreateGrsd2),
      MakeEntry<OurCvfhOptions>("ourcvfh", &CreateOurCvfh),
      MakeEntry<VcshOptions>("vcsh", &CreateVcsh),
      MakeEntry<VfhOptions>("vfh", &CreateVfh),
      MakeEntry<VoschOptions>("vosch", &CreateVosch),
      MakeEntry<XyHistogramOptions>("xy_histogram", &CreateXyHistogram),
  };
  return entries;
}

std::string KnownNames() {
  std::string names;
  for (const Entry& entry : Registry())
    names += (names.empty() ? "" : ", ") + std::string(entry.name);
  return names;
}

const Entry* FindEntry(const std::string& type) {
  for (const Entry& entry : Registry()) {
    if (type == entry.name) return &entry;
  }
  return nullptr;
}

}  // namespace

std::unique_ptr<Descriptor> CreateDescriptor(const nlohmann::json& spec,
                                             const std::string& key_path,
                                             const Document& document) {
  FieldReader reader(document, spec, key_path);  // throws unless spec is an object
  const std::string type_key = JoinKey(key_path, "type");
  const auto it = spec.find("type");
  if (it == spec.end() || it->is_null())
    reader.FailMessage(type_key, "missing; expected one of " + KnownNames());
  const Entry* entry = it->is_string() ? FindEntry(it->get<std::string>()) : nullptr;
  if (entry == nullptr) reader.Fail(type_key, "expected one of " + KnownNames(), *it);
  return entry->create(spec, key_path, document);
}

std::unique_ptr<Descriptor> CreateDescriptor(const nlohmann::json& spec) {
  Document inline_document;
  inline_document.path = "(inline)";
  inline_document.root = spec;
  return CreateDescriptor(spec, "descriptor", inline_document);
}

std::vector<std::string> DescriptorNames() {
  std::vector<std::string> names;
  for (const Entry& entry : Registry()) names.emplace_back(entry.name);
  return names;
}

std::vector<FieldDoc> DescriptorOptionDocs(const std::string& type, const std::string& prefix) {
  const Entry* entry = FindEntry(type);
  if (entry == nullptr)
    throw InputError("unknown descriptor \"" + type + "\": expected one of " + KnownNames());
  return entry->docs(prefix);
}

}  // namespace evalrun
