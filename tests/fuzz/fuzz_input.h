#pragma once
// The parsers under test read files, so every fuzz input is first written to a file with the name
// the parser expects (e.g. scene_gt.json, model.ply). Expected failures are std::exceptions (a
// clear error about bad input); anything else — a crash, a sanitizer report, a hang — is a bug.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace rag6d::fuzz {

// A folder of this process (libFuzzer forks workers with -jobs), created once.
inline const std::filesystem::path& work_dir() {
  static const std::filesystem::path dir = [] {
    const auto d = std::filesystem::temp_directory_path() / ("rag6d_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

// Writes the input to work_dir()/name and returns that path.
inline std::string input_file(const uint8_t* data, size_t size, const std::string& name) {
  const std::string path = (work_dir() / name).string();
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

// Runs parse(path) on the input, treating a thrown std::exception as the correct answer to bad input.
template <typename Parse>
int parse_input(const uint8_t* data, size_t size, const std::string& name, Parse parse) {
  const std::string path = input_file(data, size, name);
  try {
    parse(path);
  } catch (const std::exception&) {
  }
  return 0;
}

}  // namespace rag6d::fuzz
