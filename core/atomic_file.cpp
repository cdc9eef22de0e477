#include "core/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "core/input_file.h"

namespace rag6d {

namespace {

std::string temp_path_of(const std::string& path) { return path + ".tmp." + std::to_string(::getpid()); }

// The checks that need no file to be created: the path is not a folder and its folder exists.
void check_output_location(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::error_code ec;
  if (fs::is_directory(target, ec)) throw std::runtime_error(path + ": is a folder, expected a file path");
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string blocker = file_in_the_way(path);
  if (!blocker.empty()) throw std::runtime_error(path + ": " + blocker + " is not a folder");
  if (!fs::exists(folder, ec)) throw std::runtime_error(path + ": folder " + folder.string() + " does not exist");
}

// A kill cannot lose written data (it is in the page cache), a power cut can: the content must be
// on disk before the rename makes it the file, or the rename could survive a crash the data did not.
void sync_to_disk(const std::string& temp, const std::string& path) {
  const int fd = ::open(temp.c_str(), O_RDONLY);
  const bool synced = fd >= 0 && ::fsync(fd) == 0;
  if (fd >= 0) ::close(fd);
  if (!synced) throw std::runtime_error(path + ": cannot flush to disk (" + std::strerror(errno) + ")");
}

}  // namespace

void check_output_file(const std::string& path) {
  check_output_location(path);
  // A probe file tells what permission bits cannot: read-only mounts, and root on any folder.
  const std::string probe = temp_path_of(path);
  if (!std::ofstream(probe, std::ios::binary | std::ios::trunc))
    throw std::runtime_error(path + ": cannot write there (" + std::strerror(errno) + ")");
  std::error_code ignored;
  std::filesystem::remove(probe, ignored);
}

void create_output_folder(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_directory(path, ec))
    throw std::runtime_error(path + ": is a file, expected " + what);
  // A file among the parents makes create_directories fail with a bare "Not a directory".
  const std::string blocker = file_in_the_way(path);
  if (!blocker.empty()) throw std::runtime_error(path + ": " + blocker + " is not a folder");
  fs::create_directories(path, ec);
  if (ec) throw std::runtime_error(path + ": cannot create " + what + " (" + ec.message() + ")");
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  check_output_location(path);
  const std::string temp = temp_path_of(path);
  try {
    {
      std::ofstream out(temp, std::ios::binary | std::ios::trunc);
      if (!out) throw std::runtime_error(path + ": cannot write (" + std::strerror(errno) + ")");
      write(out);
      out.flush();
      if (!out) throw std::runtime_error(path + ": write failed (" + std::strerror(errno) + ")");
    }
    sync_to_disk(temp, path);
    fs::rename(temp, target);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw;
  }
}

void write_text_atomically(const std::string& path, const std::string& text) {
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

FolderWriter::FolderWriter(std::string path) : path_(std::move(path)) {
  namespace fs = std::filesystem;
  while (path_.size() > 1 && path_.back() == '/') path_.pop_back();
  temp_ = temp_path_of(path_);
  std::error_code ec;
  if (fs::exists(path_, ec) && !fs::is_directory(path_, ec))
    throw std::runtime_error(path_ + ": is a file, expected a folder");
  remove_stale_temporaries(path_);
  fs::remove_all(temp_, ec);
  if (!fs::create_directory(temp_, ec))
    throw std::runtime_error(path_ + ": cannot create a folder there (" + ec.message() + ")");
}

FolderWriter::~FolderWriter() {
  std::error_code ignored;
  if (!committed_) std::filesystem::remove_all(temp_, ignored);
}

void FolderWriter::commit() {
  namespace fs = std::filesystem;
  // rename() replaces only an empty folder: the earlier run's folder goes first, then the new one
  // takes its name.
  const std::string previous = temp_ + ".previous";
  std::error_code ec;
  const bool replaces = fs::exists(path_, ec);
  if (replaces) fs::rename(path_, previous);
  fs::rename(temp_, path_, ec);
  if (ec) {
    const std::string reason = ec.message();
    if (replaces) fs::rename(previous, path_, ec);  // the earlier folder as it was
    throw std::runtime_error(path_ + ": cannot rename the new folder into place (" + reason + ")");
  }
  committed_ = true;
  fs::remove_all(previous, ec);
}

void remove_stale_temporaries(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string prefix = target.filename().string() + ".tmp.";
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string pid = name.substr(prefix.size(), name.find('.', prefix.size()) - prefix.size());
    if (pid.empty() || pid.size() > 9 || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (::kill(static_cast<pid_t>(std::stol(pid)), 0) == 0 || errno != ESRCH) continue;  // its writer still runs
    fs::remove_all(entry.path(), ec);
  }
}

}  // namespace rag6d
