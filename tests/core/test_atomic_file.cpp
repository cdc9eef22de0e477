#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/atomic_file.h"
#include "test_data.h"

using namespace rag6d;
namespace fs = std::filesystem;

namespace {
std::string read_all(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST_CASE("atomic writes replace the file only when complete") {
  const fs::path dir = test::temp_dir("atomic");
  const std::string path = (dir / "out.txt").string();
  write_text_atomically(path, "first");
  CHECK(read_all(path) == "first");

  // A failure in the middle of writing keeps the previous content and leaves no temporary file.
  CHECK_THROWS_WITH(write_file_atomically(path, [](std::ostream& out) {
                      out << "half";
                      throw std::runtime_error("interrupted");
                    }),
                    "interrupted");
  CHECK(read_all(path) == "first");
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);

  CHECK_THROWS_WITH(write_text_atomically((dir / "missing" / "x.txt").string(), "x"), Catch::Contains("does not exist"));
  CHECK_THROWS_WITH(write_text_atomically(dir.string(), "x"), Catch::Contains("is a folder"));
  fs::remove_all(dir);
}
