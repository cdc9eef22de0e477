#include "core/safetensors.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <vector>

#include "core/atomic_file.h"
#include "core/input_file.h"

namespace rag6d {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "safetensors I/O assumes a little-endian host");

namespace {

using json = nlohmann::json;

// The reference implementation refuses headers above 100 MB; so do we (a corrupt length field
// must not make us allocate gigabytes).
constexpr uint64_t kMaxHeaderBytes = 100'000'000;

enum class FileDType { F32, F64, F16, BF16, I64, I32 };

struct Entry {
  std::string name;
  FileDType dtype;
  Shape shape;
  uint64_t begin = 0, end = 0;
};

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("safetensors: " + path + ": " + what);
}

size_t file_dtype_size(FileDType d) {
  switch (d) {
    case FileDType::F64:
    case FileDType::I64:
      return 8;
    case FileDType::F32:
    case FileDType::I32:
      return 4;
    default:
      return 2;
  }
}

FileDType parse_dtype(const std::string& path, const std::string& name, const json& value) {
  if (!value.is_string()) fail(path, "tensor '" + name + "': dtype is not a string");
  const std::string s = value.get<std::string>();
  if (s == "F32") return FileDType::F32;
  if (s == "F64") return FileDType::F64;
  if (s == "F16") return FileDType::F16;
  if (s == "BF16") return FileDType::BF16;
  if (s == "I64") return FileDType::I64;
  if (s == "I32") return FileDType::I32;
  fail(path, "tensor '" + name + "': unsupported dtype '" + s + "' (expected F32, F64, F16, BF16, I64 or I32)");
}

// Shape entries must be non-negative integers whose product, in bytes of the widest dtype, fits 62 bits
// (so that numel * dtype size never wraps around and matches a small data_offsets range).
Shape parse_shape(const std::string& path, const std::string& name, const json& value) {
  if (!value.is_array()) fail(path, "tensor '" + name + "': shape is not an array");
  Shape shape;
  uint64_t numel = 1;
  for (const json& d : value) {
    if (!d.is_number_unsigned()) fail(path, "tensor '" + name + "': shape " + value.dump() + " has a non-natural size");
    const uint64_t s = d.get<uint64_t>();
    if (s != 0 && numel > (uint64_t(1) << 59) / s)
      fail(path, "tensor '" + name + "': shape " + value.dump() + " is too large");
    numel *= s;
    shape.push_back(static_cast<int64_t>(s));
  }
  return shape;
}

Entry parse_entry(const std::string& path, const std::string& name, const json& info) {
  if (!info.is_object()) fail(path, "tensor '" + name + "': expected an object with dtype, shape, data_offsets");
  for (const char* key : {"dtype", "shape", "data_offsets"})
    if (!info.contains(key)) fail(path, "tensor '" + name + "': missing '" + key + "'");
  Entry e;
  e.name = name;
  e.dtype = parse_dtype(path, name, info["dtype"]);
  e.shape = parse_shape(path, name, info["shape"]);
  const json& off = info["data_offsets"];
  if (!off.is_array() || off.size() != 2 || !off[0].is_number_unsigned() || !off[1].is_number_unsigned())
    fail(path, "tensor '" + name + "': data_offsets must be two natural numbers [begin, end]");
  e.begin = off[0].get<uint64_t>();
  e.end = off[1].get<uint64_t>();
  if (e.end < e.begin) fail(path, "tensor '" + name + "': data_offsets " + off.dump() + " end before they begin");
  const uint64_t expected = static_cast<uint64_t>(shape_numel(e.shape)) * file_dtype_size(e.dtype);
  if (e.end - e.begin != expected)
    fail(path, "tensor '" + name + "': data_offsets " + off.dump() + " hold " + std::to_string(e.end - e.begin) +
                   " bytes but shape " + shape_str(e.shape) + " of " + info["dtype"].get<std::string>() + " needs " +
                   std::to_string(expected));
  return e;
}

// Parses the header, refusing duplicate keys at the top level (nlohmann would keep the last).
json parse_header(const std::string& path, const std::string& text) {
  std::set<std::string> seen;
  std::string duplicate;
  auto on_event = [&](int depth, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::key && depth == 1 && !seen.insert(parsed.get<std::string>()).second)
      duplicate = parsed.get<std::string>();
    return true;
  };
  json header;
  try {
    header = json::parse(text, on_event);
  } catch (const json::exception& e) {
    fail(path, std::string("header is not valid JSON: ") + e.what());
  }
  if (!duplicate.empty()) fail(path, "header lists '" + duplicate + "' twice");
  if (!header.is_object()) fail(path, "header is not a JSON object");
  return header;
}

SafetensorsMetadata parse_metadata(const std::string& path, const json& value) {
  if (!value.is_object()) fail(path, "__metadata__ is not an object");
  SafetensorsMetadata metadata;
  for (const auto& [key, v] : value.items()) {
    if (!v.is_string()) fail(path, "__metadata__ value of '" + key + "' is not a string");
    metadata[key] = v.get<std::string>();
  }
  return metadata;
}

// The tensors must tile the data buffer exactly: sorted by offset, each begins where the previous
// ends and the last ends at the end of the file (as the reference implementation requires).
void check_layout(const std::string& path, std::vector<Entry>& entries, uint64_t buffer_bytes) {
  std::sort(entries.begin(), entries.end(),
            [](const Entry& a, const Entry& b) { return a.begin != b.begin ? a.begin < b.begin : a.end < b.end; });
  uint64_t cursor = 0;
  const Entry* previous = nullptr;
  for (const Entry& e : entries) {
    if (e.begin < cursor)
      fail(path, "tensor '" + e.name + "' [" + std::to_string(e.begin) + ", " + std::to_string(e.end) + ") overlaps '" +
                     previous->name + "' ending at " + std::to_string(cursor));
    if (e.begin > cursor)
      fail(path, "tensor '" + e.name + "' begins at " + std::to_string(e.begin) + " leaving a gap after byte " +
                     std::to_string(cursor) + " of the data buffer");
    if (e.end > buffer_bytes)
      fail(path, "tensor '" + e.name + "' ends at " + std::to_string(e.end) + " beyond the data buffer of " +
                     std::to_string(buffer_bytes) + " bytes (truncated file?)");
    cursor = e.end;
    previous = &e;
  }
  if (cursor != buffer_bytes)
    fail(path,
         "data buffer has " + std::to_string(buffer_bytes) + " bytes but the tensors cover " + std::to_string(cursor));
}

float half_to_float(uint16_t h) {
  const uint32_t sign = uint32_t(h & 0x8000u) << 16;
  const uint32_t exponent = (h >> 10) & 0x1fu, mantissa = h & 0x3ffu;
  uint32_t bits;
  if (exponent == 0x1f) {
    bits = sign | 0x7f800000u | (mantissa << 13);  // inf, nan
  } else if (exponent != 0) {
    bits = sign | ((exponent + 127 - 15) << 23) | (mantissa << 13);
  } else {
    const float subnormal = std::ldexp(static_cast<float>(mantissa), -24);  // also +-0
    return sign ? -subnormal : subnormal;
  }
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

float bfloat16_to_float(uint16_t h) {
  const uint32_t bits = uint32_t(h) << 16;
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

void read_exact(std::ifstream& in, const std::string& path, uint64_t position, void* dst, uint64_t bytes,
                const std::string& what) {
  in.seekg(static_cast<std::streamoff>(position));
  in.read(static_cast<char*>(dst), static_cast<std::streamsize>(bytes));
  if (!in || static_cast<uint64_t>(in.gcount()) != bytes) fail(path, "truncated while reading " + what);
}

// A tensor stored as `Stored` values, converted to float32 one by one.
template <class Stored, class Convert>
Tensor read_converted(std::ifstream& in, const std::string& path, const Entry& e, uint64_t position, Convert convert) {
  const uint64_t bytes = e.end - e.begin;
  std::vector<Stored> raw(bytes / sizeof(Stored));
  if (bytes) read_exact(in, path, position, raw.data(), bytes, "tensor '" + e.name + "'");
  Tensor t = Tensor::empty(e.shape, DType::F32);
  float* out = t.data<float>();
  for (size_t i = 0; i < raw.size(); ++i) out[i] = convert(raw[i]);
  return t;
}

Tensor read_tensor(std::ifstream& in, const std::string& path, const Entry& e, uint64_t data_start) {
  const uint64_t position = data_start + e.begin, bytes = e.end - e.begin;
  const std::string what = "tensor '" + e.name + "'";
  if (e.dtype == FileDType::F32 || e.dtype == FileDType::F64) {
    Tensor t = Tensor::empty(e.shape, e.dtype == FileDType::F64 ? DType::F64 : DType::F32);
    if (bytes) read_exact(in, path, position, t.storage()->data, bytes, what);
    return t;
  }
  const auto to_float = [](auto v) { return static_cast<float>(v); };
  if (e.dtype == FileDType::I64) return read_converted<int64_t>(in, path, e, position, to_float);
  if (e.dtype == FileDType::I32) return read_converted<int32_t>(in, path, e, position, to_float);
  const auto convert = e.dtype == FileDType::F16 ? half_to_float : bfloat16_to_float;
  return read_converted<uint16_t>(in, path, e, position, convert);
}

}  // namespace

std::map<std::string, Tensor> load_safetensors(const std::string& path, SafetensorsMetadata* metadata) {
  try {
    check_input_file(path);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("safetensors: ") + e.what());
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open for reading");
  std::error_code ec;
  const uint64_t file_bytes = std::filesystem::file_size(path, ec);
  if (ec) fail(path, "cannot read the file size: " + ec.message());
  if (file_bytes < 8)
    fail(path, "file of " + std::to_string(file_bytes) + " bytes is shorter than the 8-byte header length");
  uint64_t header_bytes = 0;
  read_exact(in, path, 0, &header_bytes, 8, "the header length");
  if (header_bytes > kMaxHeaderBytes)
    fail(path, "header length " + std::to_string(header_bytes) + " exceeds the limit of " +
                   std::to_string(kMaxHeaderBytes) + " bytes");
  if (header_bytes > file_bytes - 8)
    fail(path, "header length " + std::to_string(header_bytes) + " goes beyond the file of " +
                   std::to_string(file_bytes) + " bytes");
  std::string text(header_bytes, '\0');
  read_exact(in, path, 8, text.data(), header_bytes, "the header");
  const json header = parse_header(path, text);

  std::vector<Entry> entries;
  for (const auto& [name, info] : header.items()) {
    if (name == "__metadata__") {
      if (metadata)
        *metadata = parse_metadata(path, info);
      else
        parse_metadata(path, info);
      continue;
    }
    entries.push_back(parse_entry(path, name, info));
  }
  if (metadata && !header.contains("__metadata__")) metadata->clear();
  const uint64_t data_start = 8 + header_bytes;
  check_layout(path, entries, file_bytes - data_start);

  std::map<std::string, Tensor> tensors;
  for (const Entry& e : entries) tensors.emplace(e.name, read_tensor(in, path, e, data_start));
  return tensors;
}

void save_safetensors(const std::string& path, const std::map<std::string, Tensor>& tensors,
                      const SafetensorsMetadata& metadata) {
  json header = json::object();
  if (!metadata.empty()) header["__metadata__"] = metadata;
  std::vector<Tensor> data;
  uint64_t offset = 0;
  for (const auto& [name, tensor] : tensors) {
    if (name == "__metadata__") fail(path, "'__metadata__' is reserved and cannot name a tensor");
    if (!tensor.defined()) fail(path, "tensor '" + name + "' is undefined");
    const Tensor t = tensor.detach().contiguous();
    const uint64_t bytes = static_cast<uint64_t>(t.numel()) * dtype_size(t.dtype());
    header[name] = {{"dtype", t.dtype() == DType::F64 ? "F64" : "F32"},
                    {"shape", t.shape()},
                    {"data_offsets", {offset, offset + bytes}}};
    offset += bytes;
    data.push_back(t);
  }
  // Pad the header with spaces so the data buffer starts 8-byte aligned, as the reference writer does.
  std::string text = header.dump();
  text.append((8 - text.size() % 8) % 8, ' ');

  write_file_atomically(path, [&](std::ostream& out) {
    const uint64_t header_bytes = text.size();
    out.write(reinterpret_cast<const char*>(&header_bytes), 8);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    for (const Tensor& t : data)
      out.write(static_cast<const char*>(t.storage()->data) + t.offset() * dtype_size(t.dtype()),
                static_cast<std::streamsize>(t.numel() * dtype_size(t.dtype())));
  });
}

}  // namespace rag6d
