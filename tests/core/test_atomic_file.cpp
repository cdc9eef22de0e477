#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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
  CHECK_THROWS_WITH(write_file_atomically(path,
                                          [](std::ostream& out) {
                                            out << "half";
                                            throw std::runtime_error("interrupted");
                                          }),
                    "interrupted");
  CHECK(read_all(path) == "first");
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);

  CHECK_THROWS_WITH(write_text_atomically((dir / "missing" / "x.txt").string(), "x"),
                    Catch::Contains("does not exist"));
  CHECK_THROWS_WITH(write_text_atomically(dir.string(), "x"), Catch::Contains("is a folder"));
  fs::remove_all(dir);
}

TEST_CASE("a folder writer shows the folder only when committed, replacing an earlier one") {
  const fs::path dir = test::temp_dir("folder_writer");
  const fs::path target = dir / "overlays";
  {
    FolderWriter writer(target.string());
    write_text_atomically(writer.temp_path() + "/a.png", "a");
    write_text_atomically(writer.temp_path() + "/b.png", "b");
    CHECK_FALSE(fs::exists(target));
    writer.commit();
  }
  CHECK(test::names_in(target) == std::vector<std::string>{"a.png", "b.png"});

  // A failure before the commit removes the new folder and keeps the earlier one as it was.
  CHECK_THROWS_WITH(
      [&] {
        FolderWriter writer(target.string());
        write_text_atomically(writer.temp_path() + "/c.png", "c");
        throw std::runtime_error("interrupted");
      }(),
      "interrupted");
  CHECK(test::names_in(dir) == std::vector<std::string>{"overlays"});
  CHECK(test::names_in(target) == std::vector<std::string>{"a.png", "b.png"});

  // A commit replaces the whole folder: no file of the earlier run is left in it.
  {
    FolderWriter writer(target.string());
    write_text_atomically(writer.temp_path() + "/c.png", "c");
    writer.commit();
  }
  CHECK(test::names_in(dir) == std::vector<std::string>{"overlays"});
  CHECK(test::names_in(target) == std::vector<std::string>{"c.png"});

  std::ofstream((dir / "plain").string()) << "x";
  CHECK_THROWS_WITH(FolderWriter((dir / "plain").string()),
                    (dir / "plain").string() + ": is a file, expected a folder");
  CHECK_THROWS_WITH(FolderWriter((dir / "missing" / "o").string()), Catch::Contains("cannot create a folder there"));
  fs::remove_all(dir);
}

TEST_CASE("a folder writer removes the temporary folders of killed writers") {
  const fs::path dir = test::temp_dir("folder_writer_stale");
  const std::string target = (dir / "overlays").string();
  for (const std::string& stale : {target + ".tmp.999999999", target + ".tmp.999999999.previous"}) {
    fs::create_directories(stale);
    std::ofstream(stale + "/x.png") << "half";
  }
  FolderWriter writer(target);
  CHECK(test::names_in(dir) == std::vector<std::string>{fs::path(writer.temp_path()).filename().string()});
  fs::remove_all(dir);
}

TEST_CASE("output folders: created with their parents, a file in the way is named") {
  const fs::path dir = test::temp_dir("output_folder");
  create_output_folder((dir / "a" / "b").string());
  CHECK(fs::is_directory(dir / "a" / "b"));
  create_output_folder((dir / "a" / "b").string());  // an existing folder is fine
  const std::string plain = (dir / "plain").string();
  std::ofstream(plain) << "x";
  CHECK_THROWS_WITH(create_output_folder(plain, "the run folder"), plain + ": is a file, expected the run folder");
  CHECK_THROWS_WITH(create_output_folder(plain + "/run/x"), plain + "/run/x: " + plain + " is not a folder");
  fs::remove_all(dir);
}
