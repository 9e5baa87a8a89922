#pragma once

// Shared by the fuzz targets (libFuzzer entry points, tests/fuzz/README.md): the loaders read
// files, so each input is written to a file of this process first. A loader may refuse an
// input only with InputError (a one-line error, exit 2); any other exception, a crash, a leak or
// undefined behaviour is a finding.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "util/error.h"

namespace evalrun::fuzz {

// `data` as the file input.<extension> in this process's scratch folder; its path.
inline std::string WriteInput(const uint8_t* data, size_t size, const std::string& extension) {
  static const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / ("evalrun_fuzz_" + std::to_string(::getpid()));
  std::filesystem::create_directories(folder);
  const std::string path = (folder / ("input." + extension)).string();
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

// Runs `load`, accepting a refusal by InputError; anything else escapes to libFuzzer.
template <class F>
void AcceptOrRefuse(F&& load) {
  try {
    load();
  } catch (const InputError&) {
  }
}

}  // namespace evalrun::fuzz
