#pragma once
// Writing outputs so that readers never see half a file: the content goes to a temporary file in
// the same folder, which is flushed and renamed over the target only when complete. An exception
// (or a kill) before the rename leaves the previous file, or none, and no partial one; the content
// is flushed to disk (fsync) before the rename, so a power cut does not leave an empty file either.
#include <functional>
#include <iosfwd>
#include <string>

namespace rag6d {

// Throws std::runtime_error naming the path unless a file can be written there: the path is not a
// folder and its folder exists and accepts new files. Commands call it before long work, so that a
// wrong --out fails at once rather than after hours of computing.
void check_output_file(const std::string& path);

// Calls write(stream) on a temporary file, then renames it to `path`. Throws std::runtime_error
// naming the path when the folder is not writable or the write fails.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);
void write_text_atomically(const std::string& path, const std::string& text);

// Removes the temporary files that writers of `path` killed before their rename left behind
// (those of processes that no longer run), e.g. before a large checkpoint is written again.
void remove_stale_temporaries(const std::string& path);

}  // namespace rag6d
