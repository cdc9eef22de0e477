#pragma once
// JSON files as the BOP format uses them: reading with errors that name the file and the key path at
// fault, and writing in the BOP toolkit's layout (one top-level entry per line) atomically.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rag6d::bop {

// A JSON value together with where it came from ("scene_gt.json: \"3\"[0].cam_R_m2c"), so that every
// accessor can say exactly what was expected where.
class JsonAt {
 public:
  // The root value of a file: keys below it are reported as "file: key.subkey[2]".
  JsonAt(const nlohmann::json& value, std::string file) : value_(&value), where_(std::move(file)), root_(true) {}

  const nlohmann::json& value() const { return *value_; }
  const std::string& where() const { return where_; }
  bool has(const std::string& key) const { return value_->is_object() && value_->contains(key); }

  JsonAt at(const std::string& key) const;  // throws when the key is missing
  JsonAt at(size_t index) const;
  size_t size() const;  // of an array or object
  void expect_object() const;
  void expect_array() const;

  int as_int() const;
  double as_double() const;
  std::string as_string() const;
  std::vector<double> as_doubles(size_t count) const;  // an array of exactly `count` numbers
  std::vector<int> as_ints(size_t count) const;
  // An integer id written as an object key ("3" -> 3).
  static int key_to_int(const std::string& key, const std::string& where);

  [[noreturn]] void fail(const std::string& expected) const;

 private:
  JsonAt(const nlohmann::json& value, std::string where, bool root)
      : value_(&value), where_(std::move(where)), root_(root) {}
  std::string child(const std::string& part, bool is_key) const;

  const nlohmann::json* value_;
  std::string where_;
  bool root_ = false;
};

// Parses a JSON file; a missing file or a syntax error names the file (and the byte offset).
nlohmann::json read_json_file(const std::string& path);

// Writes `content` to `path` via a temporary file and a rename, so readers never see half a file.
void write_text_file_atomic(const std::string& path, const std::string& content);

// The BOP toolkit's layout: an object with integer keys, one "key": value line per entry in
// ascending key order; or an array with one element per line.
std::string format_bop_json_by_id(const std::vector<std::pair<int, nlohmann::json>>& entries);
std::string format_bop_json_list(const std::vector<nlohmann::json>& elements);

}  // namespace rag6d::bop
