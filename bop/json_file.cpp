#include "bop/json_file.h"

#include "core/atomic_file.h"
#include "core/strict_json.h"

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace rag6d::bop {

namespace {
std::string type_name(const nlohmann::json& v) { return v.type_name(); }
}  // namespace

void JsonAt::fail(const std::string& expected) const {
  throw std::runtime_error(where_ + ": expected " + expected + ", got " + type_name(*value_) +
                           (value_->is_primitive() ? " " + value_->dump() : ""));
}

std::string JsonAt::child(const std::string& part, bool is_key) const {
  if (root_) return where_ + ": " + part;
  return where_ + (is_key ? "." : "") + part;
}

JsonAt JsonAt::at(const std::string& key) const {
  expect_object();
  auto it = value_->find(key);
  if (it == value_->end()) throw std::runtime_error(where_ + ": missing key \"" + key + "\"");
  return JsonAt(*it, child(key, true), false);
}

JsonAt JsonAt::at(size_t index) const {
  expect_array();
  if (index >= value_->size())
    throw std::runtime_error(where_ + ": expected at least " + std::to_string(index + 1) + " elements, got " +
                             std::to_string(value_->size()));
  return JsonAt((*value_)[index], child("[" + std::to_string(index) + "]", false), false);
}

size_t JsonAt::size() const {
  if (!value_->is_array() && !value_->is_object()) fail("an array or an object");
  return value_->size();
}

void JsonAt::expect_object() const {
  if (!value_->is_object()) fail("an object");
}

void JsonAt::expect_array() const {
  if (!value_->is_array()) fail("an array");
}

int JsonAt::as_int() const {
  constexpr int64_t lo = std::numeric_limits<int>::min(), hi = std::numeric_limits<int>::max();
  if (value_->is_number_unsigned()) {
    if (value_->get<uint64_t>() <= static_cast<uint64_t>(hi)) return static_cast<int>(value_->get<uint64_t>());
  } else if (value_->is_number_integer()) {
    const int64_t v = value_->get<int64_t>();
    if (v >= lo && v <= hi) return static_cast<int>(v);
  } else if (value_->is_number_float()) {
    // The toolkit writes some ids as floats ("obj_id": 1.0); accept those that are whole numbers.
    const double d = value_->get<double>();
    if (d >= lo && d <= hi && d == std::floor(d)) return static_cast<int>(d);
  }
  fail("an integer (32-bit)");
}

double JsonAt::as_double() const {
  if (!value_->is_number()) fail("a number");
  return value_->get<double>();
}

std::string JsonAt::as_string() const {
  if (!value_->is_string()) fail("a string");
  return value_->get<std::string>();
}

std::vector<double> JsonAt::as_doubles(size_t count) const {
  if (!value_->is_array() || value_->size() != count) fail("an array of " + std::to_string(count) + " numbers");
  std::vector<double> out;
  for (size_t i = 0; i < count; ++i) out.push_back(at(i).as_double());
  return out;
}

std::vector<int> JsonAt::as_ints(size_t count) const {
  if (!value_->is_array() || value_->size() != count) fail("an array of " + std::to_string(count) + " integers");
  std::vector<int> out;
  for (size_t i = 0; i < count; ++i) out.push_back(at(i).as_int());
  return out;
}

int JsonAt::key_to_int(const std::string& key, const std::string& where) {
  size_t used = 0;
  int id = 0;
  try {
    id = std::stoi(key, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != key.size())
    throw std::runtime_error(where + ": expected an integer id as key, got \"" + key + "\"");
  return id;
}

nlohmann::json read_json_file(const std::string& path) { return rag6d::read_json_file(path); }

void write_text_file_atomic(const std::string& path, const std::string& content) {
  const std::filesystem::path target(path);
  if (target.has_parent_path()) std::filesystem::create_directories(target.parent_path());
  write_text_atomically(path, content);
}

std::string format_bop_json_by_id(const std::vector<std::pair<int, nlohmann::json>>& entries) {
  auto sorted = entries;
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::ostringstream out;
  out << "{\n";
  for (size_t i = 0; i < sorted.size(); ++i)
    out << "  \"" << sorted[i].first << "\": " << sorted[i].second.dump() << (i + 1 < sorted.size() ? ",\n" : "\n");
  out << "}\n";
  return out.str();
}

std::string format_bop_json_list(const std::vector<nlohmann::json>& elements) {
  std::ostringstream out;
  out << "[\n";
  for (size_t i = 0; i < elements.size(); ++i)
    out << "  " << elements[i].dump() << (i + 1 < elements.size() ? ",\n" : "\n");
  out << "]\n";
  return out.str();
}

}  // namespace rag6d::bop
