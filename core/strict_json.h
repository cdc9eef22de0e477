#pragma once
// Strict reading of JSON config sections into plain structs. A struct declares its keys once with
// NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT; its default-constructed value is both the
// documentation of the defaults (serialise it) and the schema: a key the struct does not have, or
// a value of the wrong JSON type, is an error naming the key path and the file, so typos are never
// silently ignored. A null value means "use the default" (e.g. "weights": null).
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace rag6d {

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Checks `given` against the keys and types of `schema` (recursively for nested objects) and
// returns `given` with nulls replaced by the schema's defaults. `where` names the file and section,
// e.g. "configs/tiny.json: model".
nlohmann::json validate_against(const nlohmann::json& given, const nlohmann::json& schema, const std::string& where);

template <class T>
T parse_strict(const nlohmann::json& given, const std::string& where) {
  const nlohmann::json schema = T{};
  return validate_against(given, schema, where).template get<T>();
}

// Reads a JSON file; a syntax error names the file, line and column.
nlohmann::json read_json_file(const std::string& path);

}  // namespace rag6d
