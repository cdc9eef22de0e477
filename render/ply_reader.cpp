// Our own PLY reader: BOP models are plain PLY (ascii or binary) with x y z, nx ny nz,
// red green blue [alpha], texture_u texture_v and a "comment TextureFile" line. Reading it
// ourselves keeps the vertex order and count exactly as in the file (the BOP toolkit indexes
// vertices as stored) and gives errors that name the file, the line or byte and the property.
// Files with per-face "texcoord" lists are the exception: each face corner becomes a vertex.
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/input_file.h"
#include "render/mesh_readers.h"

namespace rag6d::detail {
namespace {

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };
enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;  // the item type for a list
  bool is_list = false;
  PlyType count_type = PlyType::UInt8;
};

struct PlyElement {
  std::string name;
  size_t count = 0;
  std::vector<PlyProperty> properties;
  int index_of(const std::string& property) const {
    for (size_t i = 0; i < properties.size(); ++i)
      if (properties[i].name == property) return static_cast<int>(i);
    return -1;
  }
};

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  std::string texture_file;  // from "comment TextureFile <name>"
  size_t body_offset = 0;    // first byte after "end_header\n"
  int body_first_line = 0;   // line number of the first body line (ascii)
};

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": " + what);
}

bool parse_type(const std::string& s, PlyType* type) {
  static const std::pair<const char*, PlyType> names[] = {
      {"char", PlyType::Int8},      {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},    {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16},  {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},    {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32},  {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const auto& [name, t] : names)
    if (s == name) {
      *type = t;
      return true;
    }
  return false;
}

size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8:
      return 1;
    case PlyType::Int16:
    case PlyType::UInt16:
      return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      return 8;
  }
  return 0;
}

// The value an integer colour channel has at full intensity (floats are already in [0, 1]).
double colour_scale(PlyType t) {
  switch (t) {
    case PlyType::UInt8:
    case PlyType::Int8:
      return 255.0;
    case PlyType::UInt16:
    case PlyType::Int16:
      return 65535.0;
    case PlyType::UInt32:
    case PlyType::Int32:
      return 4294967295.0;
    default:
      return 1.0;
  }
}

PlyHeader parse_header(const std::string& path, const std::string& data) {
  PlyHeader header;
  size_t pos = 0;
  int line_no = 0;
  bool saw_format = false;
  for (;;) {
    if (pos >= data.size()) fail(path, "PLY header has no 'end_header' line");
    size_t end = data.find('\n', pos);
    if (end == std::string::npos) fail(path, "PLY header has no 'end_header' line");
    std::string line = data.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = end + 1;
    ++line_no;
    const std::string where = "header line " + std::to_string(line_no) + ": ";
    std::istringstream in(line);
    std::string keyword;
    in >> keyword;
    if (line_no == 1) {
      if (keyword != "ply") fail(path, "not a PLY file (the first line is not 'ply')");
      continue;
    }
    if (keyword == "format") {
      std::string format, version;
      in >> format >> version;
      if (format == "ascii")
        header.format = PlyFormat::Ascii;
      else if (format == "binary_little_endian")
        header.format = PlyFormat::BinaryLittleEndian;
      else if (format == "binary_big_endian")
        header.format = PlyFormat::BinaryBigEndian;
      else
        fail(path,
             where + "unknown format '" + format + "' (expected ascii, binary_little_endian or binary_big_endian)");
      saw_format = true;
    } else if (keyword == "comment") {
      std::string tag, file;
      in >> tag;
      if (tag == "TextureFile") {
        std::getline(in >> std::ws, file);
        header.texture_file = file;
      }
    } else if (keyword == "obj_info" || keyword.empty()) {
      continue;
    } else if (keyword == "element") {
      PlyElement element;
      long long count = -1;
      if (!(in >> element.name >> count) || count < 0)
        fail(path, where + "expected 'element <name> <count>', got '" + line + "'");
      element.count = static_cast<size_t>(count);
      for (const PlyElement& e : header.elements)
        if (e.name == element.name) fail(path, where + "element '" + element.name + "' appears twice");
      header.elements.push_back(element);
    } else if (keyword == "property") {
      if (header.elements.empty()) fail(path, where + "property before any element");
      PlyProperty property;
      std::string type;
      in >> type;
      if (type == "list") {
        std::string count_type, item_type;
        in >> count_type >> item_type >> property.name;
        property.is_list = true;
        if (!parse_type(count_type, &property.count_type) || !parse_type(item_type, &property.type))
          fail(path, where + "unknown list types in '" + line + "'");
      } else {
        in >> property.name;
        if (!parse_type(type, &property.type)) fail(path, where + "unknown property type '" + type + "'");
      }
      if (property.name.empty()) fail(path, where + "property without a name");
      header.elements.back().properties.push_back(property);
    } else if (keyword == "end_header") {
      break;
    } else {
      fail(path, where + "unexpected keyword '" + keyword + "'");
    }
  }
  if (!saw_format) fail(path, "PLY header has no 'format' line");
  header.body_offset = pos;
  header.body_first_line = line_no + 1;
  return header;
}

// Successive values of the PLY body, ascii or binary; `where()` locates the last one for errors.
class PlyBody {
 public:
  PlyBody(const std::string& path, const std::string& data, const PlyHeader& header)
      : path_(path), data_(data), pos_(header.body_offset), format_(header.format), line_(header.body_first_line) {}

  double next(PlyType type, const std::string& what) {
    return format_ == PlyFormat::Ascii ? next_ascii(what) : next_binary(type, what);
  }

 private:
  double next_ascii(const std::string& what) {
    while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) {
      if (data_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= data_.size()) fail(path_, "file ends early, before " + what + " (truncated?)");
    const char* begin = data_.c_str() + pos_;
    char* end = nullptr;
    const double value = std::strtod(begin, &end);
    if (end == begin || (*end && !std::isspace(static_cast<unsigned char>(*end)))) {
      const std::string token(begin, std::strcspn(begin, " \t\r\n"));
      fail(path_, "line " + std::to_string(line_) + ": expected a number for " + what + ", got '" + token + "'");
    }
    pos_ += static_cast<size_t>(end - begin);
    return value;
  }

  double next_binary(PlyType type, const std::string& what) {
    const size_t n = type_size(type);
    if (pos_ + n > data_.size())
      fail(path_, "file ends early at byte " + std::to_string(pos_) + ", before " + what + " (truncated?)");
    unsigned char bytes[8];
    std::memcpy(bytes, data_.data() + pos_, n);
    pos_ += n;
    const bool host_little = [] {
      const uint16_t one = 1;
      unsigned char b;
      std::memcpy(&b, &one, 1);
      return b == 1;
    }();
    if (host_little != (format_ == PlyFormat::BinaryLittleEndian))
      for (size_t i = 0; i < n / 2; ++i) std::swap(bytes[i], bytes[n - 1 - i]);
    return decode(type, bytes);
  }

  static double decode(PlyType type, const unsigned char* b) {
    switch (type) {
      case PlyType::Int8:
        return static_cast<int8_t>(b[0]);
      case PlyType::UInt8:
        return b[0];
      case PlyType::Int16:
        return load<int16_t>(b);
      case PlyType::UInt16:
        return load<uint16_t>(b);
      case PlyType::Int32:
        return load<int32_t>(b);
      case PlyType::UInt32:
        return load<uint32_t>(b);
      case PlyType::Float32:
        return load<float>(b);
      case PlyType::Float64:
        return load<double>(b);
    }
    return 0;
  }
  template <class T>
  static T load(const unsigned char* b) {
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  }

  const std::string& path_;
  const std::string& data_;
  size_t pos_;
  PlyFormat format_;
  int line_;
};

std::string describe(const PlyElement& e, size_t row, const PlyProperty& p) {
  return e.name + " " + std::to_string(row) + " property '" + p.name + "'";
}

// Reads one list's items (the face's vertex indices), checking the count is a sane integer.
std::vector<double> read_list(PlyBody& body, const PlyElement& e, size_t row, const PlyProperty& p,
                              const std::string& path) {
  const double count = body.next(p.count_type, describe(e, row, p) + " (list length)");
  if (!(count >= 0 && count <= 1e6) || count != std::floor(count))
    fail(path, describe(e, row, p) + ": invalid list length " + std::to_string(count));
  std::vector<double> items(static_cast<size_t>(count));
  for (auto& item : items) item = body.next(p.type, describe(e, row, p));
  return items;
}

void read_vertices(PlyBody& body, const PlyElement& e, const std::string& path, Mesh* mesh) {
  const int x = e.index_of("x"), y = e.index_of("y"), z = e.index_of("z");
  if (x < 0 || y < 0 || z < 0) fail(path, "the vertex element has no x, y, z properties");
  const int nx = e.index_of("nx"), ny = e.index_of("ny"), nz = e.index_of("nz");
  const int r = e.index_of("red"), g = e.index_of("green"), b = e.index_of("blue");
  int u = e.index_of("texture_u"), v = e.index_of("texture_v");
  if (u < 0 || v < 0) u = e.index_of("s"), v = e.index_of("t");
  const bool has_normals = nx >= 0 && ny >= 0 && nz >= 0;
  const bool has_colors = r >= 0 && g >= 0 && b >= 0;
  const bool has_uvs = u >= 0 && v >= 0;
  mesh->vertices.resize(e.count);
  if (has_normals) mesh->normals.resize(e.count);
  if (has_colors) mesh->colors.resize(e.count);
  if (has_uvs) mesh->uvs.resize(e.count);
  const double cs = has_colors ? colour_scale(e.properties[r].type) : 1.0;

  std::vector<double> row(e.properties.size());
  for (size_t i = 0; i < e.count; ++i) {
    for (size_t p = 0; p < e.properties.size(); ++p) {
      if (e.properties[p].is_list)
        read_list(body, e, i, e.properties[p], path);  // not ours: skipped
      else
        row[p] = body.next(e.properties[p].type, describe(e, i, e.properties[p]));
    }
    const Eigen::Vector3d position(row[x], row[y], row[z]);
    if (!(position.array().abs() <= std::numeric_limits<float>::max()).all())
      fail(path, "vertex " + std::to_string(i) + " has a coordinate that is not a finite float");
    mesh->vertices[i] = position.cast<float>();
    if (has_normals) mesh->normals[i] = Eigen::Vector3d(row[nx], row[ny], row[nz]).cast<float>();
    if (has_colors) mesh->colors[i] = (Eigen::Vector3d(row[r], row[g], row[b]) / cs).cast<float>();
    if (has_uvs) mesh->uvs[i] = Eigen::Vector2d(row[u], row[v]).cast<float>();
  }
}

// Per-face texture coordinates ("property list uchar float texcoord", two per corner) become
// per-vertex ones by giving every face corner its own vertex.
void split_corners(const std::vector<Eigen::Vector2f>& corner_uvs, Mesh* mesh) {
  Mesh split;
  for (size_t f = 0; f < mesh->faces.size(); ++f) {
    Eigen::Vector3i face;
    for (int k = 0; k < 3; ++k) {
      const int v = mesh->faces[f][k];
      face[k] = static_cast<int>(split.vertices.size());
      split.vertices.push_back(mesh->vertices[v]);
      if (!mesh->normals.empty()) split.normals.push_back(mesh->normals[v]);
      if (!mesh->colors.empty()) split.colors.push_back(mesh->colors[v]);
      split.uvs.push_back(corner_uvs[3 * f + k]);
    }
    split.faces.push_back(face);
  }
  *mesh = std::move(split);
}

void read_faces(PlyBody& body, const PlyElement& e, const std::string& path, Mesh* mesh) {
  int indices = e.index_of("vertex_indices");
  if (indices < 0) indices = e.index_of("vertex_index");
  if (indices < 0 || !e.properties[indices].is_list)
    fail(path, "the face element has no 'vertex_indices' list property");
  const int texcoords = e.index_of("texcoord");
  std::vector<Eigen::Vector2f> corner_uvs;
  mesh->faces.reserve(e.count);
  const double n_vertices = static_cast<double>(mesh->vertices.size());
  for (size_t i = 0; i < e.count; ++i) {
    std::vector<double> ids, uvs;
    for (size_t p = 0; p < e.properties.size(); ++p) {
      const PlyProperty& prop = e.properties[p];
      if (static_cast<int>(p) == indices)
        ids = read_list(body, e, i, prop, path);
      else if (static_cast<int>(p) == texcoords && prop.is_list)
        uvs = read_list(body, e, i, prop, path);
      else if (prop.is_list)
        read_list(body, e, i, prop, path);
      else
        body.next(prop.type, describe(e, i, prop));
    }
    if (ids.size() < 3)
      fail(path, "face " + std::to_string(i) + " has " + std::to_string(ids.size()) + " vertices (need 3 or more)");
    for (double id : ids)
      if (!(id >= 0 && id < n_vertices) || id != std::floor(id))
        fail(path, "face " + std::to_string(i) + " refers to vertex " + std::to_string(id) + " but there are " +
                       std::to_string(mesh->vertices.size()) + " vertices");
    if (texcoords >= 0 && uvs.size() != 2 * ids.size())
      fail(path, "face " + std::to_string(i) + " has " + std::to_string(uvs.size()) + " texcoord values for " +
                     std::to_string(ids.size()) + " corners (expected two per corner)");
    for (size_t k = 1; k + 1 < ids.size(); ++k) {  // polygons as triangle fans
      mesh->faces.emplace_back(static_cast<int>(ids[0]), static_cast<int>(ids[k]), static_cast<int>(ids[k + 1]));
      if (texcoords >= 0)
        for (size_t c : {size_t{0}, k, k + 1}) corner_uvs.emplace_back(uvs[2 * c], uvs[2 * c + 1]);
    }
  }
  if (texcoords >= 0) split_corners(corner_uvs, mesh);
}

void skip_element(PlyBody& body, const PlyElement& e, const std::string& path) {
  for (size_t i = 0; i < e.count; ++i)
    for (const PlyProperty& p : e.properties) {
      if (p.is_list)
        read_list(body, e, i, p, path);
      else
        body.next(p.type, describe(e, i, p));
    }
}

void load_texture(const std::string& path, const std::string& texture_file, Mesh* mesh) {
  const std::filesystem::path texture = std::filesystem::path(path).parent_path() / texture_file;
  if (std::filesystem::is_regular_file(texture)) mesh->texture = cv::imread(texture.string(), cv::IMREAD_COLOR);
  if (mesh->texture.empty())
    fail(path, "cannot read the texture image '" + texture.string() + "' named by 'comment TextureFile'");
  mesh->texture_path = std::filesystem::absolute(texture).string();
}

// The body must hold every row the header announces (each value takes at least one byte, ascii or
// binary), so that an absurd element count fails here instead of allocating for it.
void check_element_counts(const std::string& path, const PlyHeader& header, size_t body_bytes) {
  uint64_t needed = 0;
  for (const PlyElement& e : header.elements) {
    if (e.count == 0) continue;
    if (e.properties.empty())
      fail(path, "element '" + e.name + "' has " + std::to_string(e.count) + " rows but no properties");
    uint64_t row_bytes = 0;
    for (const PlyProperty& p : e.properties)
      row_bytes += header.format == PlyFormat::Ascii ? 1 : type_size(p.is_list ? p.count_type : p.type);
    if (e.count > (body_bytes - needed) / row_bytes)
      fail(path, "element '" + e.name + "' announces " + std::to_string(e.count) + " rows, more than the " +
                     std::to_string(body_bytes) + " bytes after the header can hold (truncated?)");
    needed += e.count * row_bytes;
  }
}

}  // namespace

Mesh read_ply(const std::string& path) {
  const std::string data = read_input_file(path);
  if (data.empty()) fail(path, "the file is empty, expected a PLY model");
  const PlyHeader header = parse_header(path, data);
  check_element_counts(path, header, data.size() - header.body_offset);
  PlyBody body(path, data, header);
  Mesh mesh;
  bool saw_vertices = false;
  for (const PlyElement& e : header.elements) {
    if (e.name == "vertex") {
      read_vertices(body, e, path, &mesh);
      saw_vertices = true;
    } else if (e.name == "face") {
      if (!saw_vertices) fail(path, "the face element comes before the vertex element");
      read_faces(body, e, path, &mesh);
    } else {
      skip_element(body, e, path);
    }
  }
  if (!saw_vertices) fail(path, "PLY file has no vertex element");
  if (!header.texture_file.empty() && !mesh.uvs.empty()) load_texture(path, header.texture_file, &mesh);
  return mesh;
}

}  // namespace rag6d::detail
