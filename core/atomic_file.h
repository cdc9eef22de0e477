#pragma once
// Writing outputs so that readers never see half a file: the content goes to a temporary file in
// the same folder, which is flushed and renamed over the target only when complete. An exception
// (or a kill) before the rename leaves the previous file, or none, and no partial one.
#include <functional>
#include <iosfwd>
#include <string>

namespace rag6d {

// Calls write(stream) on a temporary file, then renames it to `path`. Throws std::runtime_error
// naming the path when the folder is not writable or the write fails.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);
void write_text_atomically(const std::string& path, const std::string& text);

}  // namespace rag6d
