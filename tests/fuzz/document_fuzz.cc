// Config and manifest text: the first byte picks JSON (even) or YAML (odd); the text up to the
// last newline is the file, read by LoadDocument (limits, duplicate keys, extends); what follows
// it is one --set override; then the options reader with every check of a dataset manifest.

#include <cstddef>
#include <cstdint>
#include <string>

#include "config/document.h"
#include "config/fields.h"
#include "dataset/manifest.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace evalrun;
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  const size_t newline = text.rfind('\n');
  const std::string file = newline == std::string::npos ? text : text.substr(0, newline + 1);
  const std::string assignment = newline == std::string::npos ? "" : text.substr(newline + 1);
  const std::string path = fuzz::WriteInput(reinterpret_cast<const uint8_t*>(file.data()),
                                            file.size(), data[0] % 2 == 0 ? "json" : "yaml");
  fuzz::AcceptOrRefuse([&] {
    Document document = LoadDocument(path);
    if (!assignment.empty()) ApplyOverride(assignment, &document);
    ReadOptions<ManifestOptions>(document);
  });
  return 0;
}
