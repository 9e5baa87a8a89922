#pragma once

#include <string>
#include <vector>

#include "dataset/mesh.h"

namespace evalrun {

// The objects of one dataset manifest (datasets/*.json|yaml), loaded and ready to render.
struct Catalog {
  std::string name;
  std::string manifest_path;
  std::vector<ObjectModel> objects;

  // Throws InputError naming the manifest and listing the known ids when `id` is unknown.
  const ObjectModel& Find(const std::string& id) const;
};

// Loads a manifest and every object in it. Paths in the manifest are relative to its folder.
// Bad manifests or model files throw InputError with a one-line message naming the file and,
// for the manifest, the key path: "datasets/x.json: objects[2].scale: expected a positive
// number, found -1".
Catalog LoadCatalog(const std::string& manifest_path);

// Only the objects whose ids are listed (all when `ids` is empty), in the manifest's order.
Catalog LoadCatalog(const std::string& manifest_path, const std::vector<std::string>& ids);

}  // namespace evalrun
