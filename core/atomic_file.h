#pragma once
// Writing outputs so that readers never see half a file: the content goes to a temporary file in
// the same folder, which is flushed and renamed over the target only when complete. An exception
// (or a kill) before the rename leaves the previous file, or none, and no partial one; the content
// is flushed to disk (fsync) before the rename, so a power cut does not leave an empty file either.
// A folder of outputs is written the same way (FolderWriter).
#include <functional>
#include <iosfwd>
#include <string>

namespace rag6d {

// Throws std::runtime_error naming the path unless a file can be written there: the path is not a
// folder and its folder exists and accepts new files. Commands call it before long work, so that a
// wrong --out fails at once rather than after hours of computing.
void check_output_file(const std::string& path);

// Creates the folder `path` (and its missing parents) that outputs go into. Throws
// std::runtime_error "PATH: ..." when it is a file, lies below a file, or cannot be created; `what`
// names the folder in the message ("the run folder").
void create_output_folder(const std::string& path, const std::string& what = "the folder");

// Calls write(stream) on a temporary file, then renames it to `path`. Throws std::runtime_error
// naming the path when the folder is not writable or the write fails.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);
void write_text_atomically(const std::string& path, const std::string& text);

// Fills a folder as a whole: files go into a temporary sibling folder, which commit() renames to
// `path` (replacing the folder of an earlier run). Destroyed without commit (an exception), it
// removes the temporary folder and leaves `path` as it was, or absent.
class FolderWriter {
 public:
  // Throws std::runtime_error naming the path when it is a file or its folder does not accept a
  // new folder; removes the temporary folders that killed writers of `path` left behind.
  explicit FolderWriter(std::string path);
  ~FolderWriter();
  FolderWriter(const FolderWriter&) = delete;
  FolderWriter& operator=(const FolderWriter&) = delete;

  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return temp_; }  // where the files are written
  void commit();

 private:
  std::string path_, temp_;
  bool committed_ = false;
};

// Removes the temporary files (or folders) that writers of `path` killed before their rename left behind
// (those of processes that no longer run), e.g. before a large checkpoint is written again.
void remove_stale_temporaries(const std::string& path);

}  // namespace rag6d
