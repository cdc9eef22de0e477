#pragma once
// Opening an input file so that a wrong path gets an error saying what is wrong with it: it does not
// exist, it is a folder, or it cannot be read (permissions). std::ifstream alone "opens" a folder
// and reads nothing, which readers would then report as an empty or malformed file. A folder given
// as input is checked the same way: a file there is not a missing folder.
#include <string>

namespace rag6d {

// The file that keeps `path` from existing: its nearest existing parent when that is not a folder
// ("a/b" for "a/b/c/d" when a/b is a file); empty when there is none.
std::string file_in_the_way(const std::string& path);

// Throws std::runtime_error "PATH: ..." unless `path` is an existing, readable regular file.
void check_input_file(const std::string& path);

// Throws std::runtime_error "PATH: ..." unless `path` is an existing folder that can be listed;
// `what` names it in the message ("the models folder").
void check_input_folder(const std::string& path, const std::string& what = "the folder");

// The whole file, byte for byte, after check_input_file.
std::string read_input_file(const std::string& path);

// Resolves `path` against `base_dir` unless it is absolute or empty.
std::string resolve_path(const std::string& path, const std::string& base_dir);

}  // namespace rag6d
