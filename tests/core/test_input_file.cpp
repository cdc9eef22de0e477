#include <catch2/catch.hpp>

#include <unistd.h>

#include <fstream>

#include "core/atomic_file.h"
#include "core/input_file.h"
#include "test_data.h"

using namespace rag6d;
using Catch::Contains;
namespace fs = std::filesystem;

TEST_CASE("input files: a missing path, a folder and a file are told apart") {
  const fs::path dir = test::temp_dir("input_file");
  const std::string file = (dir / "a.txt").string();
  std::ofstream(file) << "abc";
  CHECK(read_input_file(file) == "abc");
  CHECK_THROWS_WITH(check_input_file((dir / "b.txt").string()), (dir / "b.txt").string() + ": no such file");
  CHECK_THROWS_WITH(read_input_file(dir.string()), dir.string() + ": is a folder, expected a file");
  CHECK_THROWS_WITH(check_input_file(file + "/b/c.txt"), file + "/b/c.txt: " + file + " is not a folder");
  fs::remove_all(dir);
}

TEST_CASE("input folders: a missing path and a file are told apart") {
  const fs::path dir = test::temp_dir("input_folder");
  const std::string file = (dir / "models").string();
  std::ofstream(file) << "abc";
  CHECK_NOTHROW(check_input_folder(dir.string()));
  CHECK_THROWS_WITH(check_input_folder(file, "the models folder"), file + ": is a file, expected the models folder");
  CHECK_THROWS_WITH(check_input_folder((dir / "none").string(), "the models folder"),
                    (dir / "none").string() + ": the models folder does not exist");
  CHECK_THROWS_WITH(check_input_folder(file + "/sub", "the models folder"),
                    file + "/sub: " + file + " is not a folder");
  fs::remove_all(dir);
}

TEST_CASE("output files: a folder, a missing folder or a file as folder fail before any work") {
  const fs::path dir = test::temp_dir("output_file");
  std::ofstream((dir / "plain").string()) << "x";
  CHECK_NOTHROW(check_output_file((dir / "out.json").string()));
  CHECK_THROWS_WITH(check_output_file(dir.string()), Contains("is a folder, expected a file path"));
  CHECK_THROWS_WITH(check_output_file((dir / "missing" / "out.json").string()), Contains("does not exist"));
  CHECK_THROWS_WITH(check_output_file((dir / "plain" / "out.json").string()), Contains("is not a folder"));
  CHECK_THROWS_WITH(check_output_file((dir / "plain" / "sub" / "out.json").string()),
                    Contains((dir / "plain").string() + " is not a folder"));
  // The probe leaves nothing behind.
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir)) ++files;
  CHECK(files == 1);
  fs::remove_all(dir);
}

TEST_CASE("stale temporaries of killed writers are removed, a running writer's are kept") {
  const fs::path dir = test::temp_dir("stale_temporaries");
  const std::string target = (dir / "checkpoint.safetensors").string();
  const std::string dead = target + ".tmp.999999999";  // above any pid_max: no such process
  const std::string alive = target + ".tmp." + std::to_string(::getpid());
  const std::string other = (dir / "other.safetensors.tmp.999999999").string();
  for (const std::string& f : {dead, alive, other}) std::ofstream(f) << "partial";
  remove_stale_temporaries(target);
  CHECK_FALSE(fs::exists(dead));
  CHECK(fs::exists(alive));
  CHECK(fs::exists(other));
  fs::remove_all(dir);
}
