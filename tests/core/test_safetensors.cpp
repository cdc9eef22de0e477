#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "core/random.h"
#include "core/safetensors.h"
#include "test_data.h"

using namespace rag6d;
using Catch::Contains;
namespace fs = std::filesystem;

namespace {

// A file made of an explicit header length, header text and data bytes.
void write_raw(const fs::path& path, uint64_t header_length, const std::string& header, const std::string& data) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(&header_length), 8);
  out << header << data;
}

void write_raw(const fs::path& path, const std::string& header, const std::string& data) {
  write_raw(path, header.size(), header, data);
}

template <class T>
std::string bytes_of(const std::vector<T>& values) {
  std::string s(values.size() * sizeof(T), '\0');
  std::memcpy(s.data(), values.data(), s.size());
  return s;
}

std::string file_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST_CASE("safetensors round trip keeps F32, F64, shapes and metadata") {
  const fs::path dir = test::temp_dir("safetensors");
  const std::string path = (dir / "model.safetensors").string();
  Generator gen(3);
  const Tensor w = randn({4, 3}, gen);
  const Tensor d = randn({2, 2, 2}, gen, DType::F64);
  const Tensor scalar = full({}, 2.5);
  const Tensor empty = zeros({0, 5});
  const Tensor transposed = randn({3, 5}, gen).transpose(0, 1);  // saved through a contiguous copy
  const SafetensorsMetadata meta{{"format", "pt"}, {"note", "unit \"test\""}};
  save_safetensors(path, {{"blocks.0.weight", w}, {"d", d}, {"s", scalar}, {"e", empty}, {"t", transposed}}, meta);

  SafetensorsMetadata loaded_meta{{"stale", "x"}};
  const auto loaded = load_safetensors(path, &loaded_meta);
  CHECK(loaded_meta == meta);
  REQUIRE(loaded.size() == 5);
  CHECK(loaded.at("blocks.0.weight").dtype() == DType::F32);
  CHECK(loaded.at("blocks.0.weight").to_floats() == w.to_floats());
  CHECK(loaded.at("d").dtype() == DType::F64);
  CHECK(loaded.at("d").shape() == Shape{2, 2, 2});
  CHECK(loaded.at("d").to_doubles() == d.to_doubles());
  CHECK(loaded.at("s").shape() == Shape{});
  CHECK(loaded.at("s").item() == 2.5);
  CHECK(loaded.at("e").shape() == Shape{0, 5});
  CHECK(loaded.at("t").shape() == Shape{5, 3});
  CHECK(loaded.at("t").to_floats() == transposed.to_floats());
  // The data buffer starts 8-byte aligned and no temporary file is left behind.
  uint64_t header_length = 0;
  std::memcpy(&header_length, file_text(path).data(), 8);
  CHECK(header_length % 8 == 0);
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);

  // A file without metadata clears the caller's map.
  save_safetensors(path, {{"w", w}});
  load_safetensors(path, &loaded_meta);
  CHECK(loaded_meta.empty());
  fs::remove_all(dir);
}

TEST_CASE("safetensors decodes F16 and BF16 to float32") {
  const fs::path dir = test::temp_dir("safetensors_half");
  const fs::path path = dir / "half.safetensors";
  // F16: 1, -2, 1/3 (rounded), the smallest subnormal 2^-24, the largest finite 65504, +inf, -0.
  // BF16: 1, -5, 3.140625.
  const std::string f16 = bytes_of<uint16_t>({0x3C00, 0xC000, 0x3555, 0x0001, 0x7BFF, 0x7C00, 0x8000});
  const std::string bf16 = bytes_of<uint16_t>({0x3F80, 0xC0A0, 0x4049});
  write_raw(path,
            R"({"h":{"dtype":"F16","shape":[7],"data_offsets":[0,14]},)"
            R"("b":{"dtype":"BF16","shape":[1,3],"data_offsets":[14,20]}})",
            f16 + bf16);
  const auto t = load_safetensors(path.string());
  const std::vector<float> h = t.at("h").to_floats();
  CHECK(t.at("h").dtype() == DType::F32);
  CHECK(h[0] == 1.0f);
  CHECK(h[1] == -2.0f);
  CHECK(h[2] == 0.333251953125f);
  CHECK(h[3] == std::ldexp(1.0f, -24));
  CHECK(h[4] == 65504.0f);
  CHECK(h[5] == std::numeric_limits<float>::infinity());
  CHECK(h[6] == 0.0f);
  CHECK(std::signbit(h[6]));
  CHECK(t.at("b").shape() == Shape{1, 3});
  CHECK(t.at("b").to_floats() == std::vector<float>{1.0f, -5.0f, 3.140625f});
  fs::remove_all(dir);
}

TEST_CASE("safetensors decodes the integer I64 and I32 (PyTorch's num_batches_tracked) to float32") {
  const fs::path dir = test::temp_dir("safetensors_int");
  const fs::path path = dir / "int.safetensors";
  write_raw(path,
            R"({"bn.num_batches_tracked":{"dtype":"I64","shape":[],"data_offsets":[0,8]},)"
            R"("i":{"dtype":"I32","shape":[3],"data_offsets":[8,20]}})",
            bytes_of<int64_t>({123456}) + bytes_of<int32_t>({-7, 0, 1 << 24}));
  const auto t = load_safetensors(path.string());
  CHECK(t.at("bn.num_batches_tracked").dtype() == DType::F32);
  CHECK(t.at("bn.num_batches_tracked").shape() == Shape{});
  CHECK(t.at("bn.num_batches_tracked").item() == 123456);
  CHECK(t.at("i").to_floats() == std::vector<float>{-7.0f, 0.0f, 16777216.0f});
  fs::remove_all(dir);
}

TEST_CASE("safetensors rejects corrupt files naming the file and the fault") {
  const fs::path dir = test::temp_dir("safetensors_bad");
  const std::string path = (dir / "bad.safetensors").string();
  const std::string eight_bytes(8, '\0');
  auto expect_error = [&](const std::string& what) {
    REQUIRE_THROWS_WITH(load_safetensors(path), Contains(path) && Contains(what));
  };
  SECTION("missing file") { REQUIRE_THROWS_WITH(load_safetensors(path), Contains(path) && Contains("no such file")); }
  SECTION("shorter than the header length field") {
    write_raw(path, 3, "", "");
    std::filesystem::resize_file(path, 5);
    expect_error("shorter than the 8-byte header length");
  }
  SECTION("header length beyond the file") {
    write_raw(path, 1000, "{}", "");
    expect_error("header length 1000 goes beyond the file");
  }
  SECTION("absurd header length") {
    write_raw(path, uint64_t(1) << 40, "{}", "");
    expect_error("exceeds the limit");
  }
  SECTION("truncated data") {
    save_safetensors(path, {{"a", ones({4})}, {"b", ones({8})}});
    std::filesystem::resize_file(path, std::filesystem::file_size(path) - 4);
    expect_error("tensor 'b' ends at 48 beyond the data buffer of 44 bytes");
  }
  SECTION("overlapping offsets") {
    write_raw(path,
              R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
              R"("b":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})",
              std::string(12, '\0'));
    expect_error("tensor 'b' [4, 12) overlaps 'a'");
  }
  SECTION("a gap in the data buffer") {
    write_raw(path, R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})", eight_bytes);
    expect_error("leaving a gap");
  }
  SECTION("bytes left over after the last tensor") {
    write_raw(path, R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", eight_bytes);
    expect_error("data buffer has 8 bytes but the tensors cover 4");
  }
  SECTION("unknown dtype") {
    write_raw(path, R"({"a":{"dtype":"Q4","shape":[1],"data_offsets":[0,4]}})", std::string(4, '\0'));
    expect_error("tensor 'a': unsupported dtype 'Q4'");
  }
  SECTION("size not matching the shape") {
    write_raw(path, R"({"a":{"dtype":"F64","shape":[2],"data_offsets":[0,8]}})", eight_bytes);
    expect_error("shape [2] of F64 needs 16");
  }
  SECTION("duplicate names") {
    write_raw(path,
              R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
              R"("a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})",
              eight_bytes);
    expect_error("header lists 'a' twice");
  }
  SECTION("malformed JSON") {
    write_raw(path, R"({"a":{"dtype":"F32",)", "");
    expect_error("header is not valid JSON");
  }
  SECTION("missing field, negative size, non-string metadata") {
    write_raw(path, R"({"a":{"dtype":"F32","shape":[1]}})", "");
    expect_error("tensor 'a': missing 'data_offsets'");
    write_raw(path, R"({"a":{"dtype":"F32","shape":[-1],"data_offsets":[0,0]}})", "");
    expect_error("non-natural size");
    write_raw(path, R"({"__metadata__":{"epoch":3}})", "");
    expect_error("__metadata__ value of 'epoch' is not a string");
  }
  fs::remove_all(dir);
}

TEST_CASE("save_safetensors leaves an existing file intact when it fails") {
  const fs::path dir = test::temp_dir("safetensors_atomic");
  const std::string path = (dir / "keep.safetensors").string();
  save_safetensors(path, {{"w", ones({2})}});
  const std::string before = file_text(path);
  REQUIRE_THROWS_WITH(save_safetensors(path, {{"__metadata__", ones({2})}}), Contains(path) && Contains("reserved"));
  CHECK(file_text(path) == before);
  REQUIRE_THROWS_WITH(save_safetensors((dir / "no_such_dir" / "x.safetensors").string(), {{"w", ones({2})}}),
                      Contains("does not exist"));
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);
  fs::remove_all(dir);
}

TEST_CASE("safetensors: a shape whose byte size wraps around 64 bits is refused") {
  const fs::path dir = test::temp_dir("safetensors_wrap");
  const fs::path path = dir / "wrap.safetensors";
  // 2^61 F64 elements are 2^64 bytes, which wraps to 0 and would match empty data_offsets.
  write_raw(path, R"({"w":{"dtype":"F64","shape":[2305843009213693952],"data_offsets":[0,0]}})", "");
  CHECK_THROWS_WITH(load_safetensors(path.string()), Contains(path.string()) && Contains("is too large"));
  fs::create_directories(dir / "folder.safetensors");
  CHECK_THROWS_WITH(load_safetensors((dir / "folder.safetensors").string()), Contains("is a folder"));
  fs::remove_all(dir);
}
