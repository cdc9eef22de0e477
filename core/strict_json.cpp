#include "core/strict_json.h"

#include "core/input_file.h"

namespace rag6d {

namespace {
const char* type_word(const nlohmann::json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "a boolean";
  if (v.is_number_integer()) return "an integer";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "a list";
  return "an object";
}

bool same_kind(const nlohmann::json& value, const nlohmann::json& expected) {
  if (expected.is_null()) return true;  // schema leaves the type open
  if (expected.is_number_integer()) return value.is_number_integer();
  if (expected.is_number()) return value.is_number();  // an integer is a fine float
  return value.type() == expected.type();
}
}  // namespace

nlohmann::json validate_against(const nlohmann::json& given, const nlohmann::json& schema, const std::string& where) {
  if (given.is_null()) return schema;
  if (!given.is_object()) throw ConfigError(where + ": expected an object, got " + type_word(given));
  nlohmann::json out = schema;
  for (const auto& [key, value] : given.items()) {
    if (!schema.contains(key)) {
      std::string known;
      for (const auto& [k, v] : schema.items()) known += (known.empty() ? "" : ", ") + k;
      throw ConfigError(where + ": unknown key '" + key + "' (known keys: " + known + ")");
    }
    const nlohmann::json& expected = schema.at(key);
    const std::string path = where + "." + key;
    if (value.is_null()) continue;  // keep the default
    if (expected.is_object() && !expected.empty()) {
      out[key] = validate_against(value, expected, path);
    } else if (!same_kind(value, expected)) {
      throw ConfigError(path + ": expected " + type_word(expected) + ", got " + type_word(value) + " (" + value.dump() +
                        ")");
    } else {
      out[key] = value;
    }
  }
  return out;
}

nlohmann::json read_json_file(const std::string& path) {
  std::string s;
  try {
    s = read_input_file(path);
  } catch (const std::runtime_error& e) {
    throw ConfigError(e.what());
  }
  if (s.find_first_not_of(" \t\r\n") == std::string::npos)
    throw ConfigError(path + ": the file is empty, expected JSON");
  try {
    return nlohmann::json::parse(s);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is the offset of the error; turn it into line:column.
    int line = 1, column = 1;
    for (size_t i = 0; i + 1 < e.byte && i < s.size(); ++i) {
      if (s[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string what = e.what();
    const size_t colon = what.find("syntax error");
    throw ConfigError(path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": invalid JSON (" +
                      (colon == std::string::npos ? what : what.substr(colon)) + ")");
  }
}

}  // namespace rag6d
