// BOP JSON that evalrun reads: a models_info.json (symmetries, sizes) through the catalog, the
// way a dataset manifest with bop_obj_id entries reads it. The input is the models_info.json
// beside a fixed manifest of three objects (ids 1, 2, 3: a mesh in millimetres and a cylinder).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "dataset/catalog.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace evalrun;
  const std::string info = fuzz::WriteInput(data, size, "json");
  const std::filesystem::path folder = std::filesystem::path(info).parent_path();
  static const bool written = [&] {
    std::filesystem::copy_file(std::string(EVALRUN_SOURCE_DIR) + "/tests/data/bop/box_mm.obj",
                               folder / "box_mm.obj",
                               std::filesystem::copy_options::overwrite_existing);
    std::ofstream(folder / "manifest.json") << R"({"name": "bop_fuzz",
      "bop_models_info": "input.json",
      "objects": [
        {"id": "box", "file": "box_mm.obj", "scale": 0.001, "bop_obj_id": 1},
        {"id": "can", "shape": "cylinder", "radius": 30, "height": 80, "scale": 0.001,
         "bop_obj_id": 2},
        {"id": "plain", "file": "box_mm.obj", "scale": 0.001, "bop_obj_id": 3}]})";
    return true;
  }();
  (void)written;
  fuzz::AcceptOrRefuse([&] { LoadCatalog((folder / "manifest.json").string()); });
  return 0;
}
