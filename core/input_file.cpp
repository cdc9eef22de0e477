#include "core/input_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace rag6d {

namespace {

// "PATH: what" for a path that does not exist, naming a file among its parents when there is one.
std::runtime_error missing(const std::string& path, const std::string& what) {
  const std::string blocker = file_in_the_way(path);
  return std::runtime_error(path + ": " + (blocker.empty() ? what : blocker + " is not a folder"));
}

}  // namespace

std::string file_in_the_way(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (fs::path parent = fs::path(path).parent_path(); !parent.empty(); parent = parent.parent_path()) {
    if (fs::is_directory(parent, ec)) return "";
    if (fs::exists(parent, ec)) return parent.string();
    if (parent == parent.root_path()) break;
  }
  return "";
}

void check_input_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) throw missing(path, "no such file");
  if (fs::is_directory(status)) throw std::runtime_error(path + ": is a folder, expected a file");
  if (!fs::is_regular_file(status)) throw std::runtime_error(path + ": not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open for reading (" + std::strerror(errno) + ")");
}

void check_input_folder(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) throw missing(path, what + " does not exist");
  if (!fs::is_directory(status)) throw std::runtime_error(path + ": is a file, expected " + what);
  const fs::directory_iterator listing(path, ec);  // fails without read permission
  if (ec) throw std::runtime_error(path + ": cannot list " + what + " (" + ec.message() + ")");
}

std::string read_input_file(const std::string& path) {
  check_input_file(path);
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw std::runtime_error(path + ": read failed (" + std::strerror(errno) + ")");
  return text.str();
}

std::string resolve_path(const std::string& path, const std::string& base_dir) {
  if (path.empty() || std::filesystem::path(path).is_absolute() || base_dir.empty()) return path;
  return (std::filesystem::path(base_dir) / path).lexically_normal().string();
}

}  // namespace rag6d
