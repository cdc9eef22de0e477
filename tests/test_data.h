#pragma once
// Locations of test inputs. The shared LM-O data is optional: tests that need it call
// REQUIRE_SHARED_DATA() and are skipped, with a message, when it is absent.
#include <unistd.h>
#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>
#include <vector>

namespace rag6d::test {

inline std::string shared_data() {
  if (const char* env = std::getenv("RAG6D_SHARED_DATA")) return env;
  return RAG6D_SHARED_DATA;
}
inline std::string lmo_dir() { return shared_data() + "/lmo"; }
inline std::string source_dir() { return RAG6D_SOURCE_DIR; }

// A fresh, empty temporary folder per call, removed by the caller (or left for inspection on failure).
inline std::filesystem::path temp_dir(const std::string& tag) {
  auto dir = std::filesystem::temp_directory_path() /
             ("rag6d_test_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(::rand()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// The names of the entries of a folder, sorted: what a command left behind.
inline std::vector<std::string> names_in(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace rag6d::test

// Catch2 v2 has no SKIP: warn and return, so the test is visibly skipped in the output.
#define REQUIRE_SHARED_DATA()                                                            \
  do {                                                                                   \
    if (!std::filesystem::exists(rag6d::test::lmo_dir() + "/models/models_info.json")) { \
      WARN("skipped: shared LM-O data not found at " << rag6d::test::lmo_dir());         \
      return;                                                                            \
    }                                                                                    \
  } while (0)
