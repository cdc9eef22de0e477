#pragma once
// Opening an input file so that a wrong path gets an error saying what is wrong with it: it does not
// exist, it is a folder, or it cannot be read (permissions). std::ifstream alone "opens" a folder
// and reads nothing, which readers would then report as an empty or malformed file.
#include <string>

namespace rag6d {

// Throws std::runtime_error "PATH: ..." unless `path` is an existing, readable regular file.
void check_input_file(const std::string& path);

// The whole file, byte for byte, after check_input_file.
std::string read_input_file(const std::string& path);

}  // namespace rag6d
