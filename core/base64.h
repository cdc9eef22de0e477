#pragma once
// Base64 (RFC 4648, with padding): for images inlined as data: URIs in HTML reports.
#include <string>
#include <vector>

namespace rag6d {

std::string base64_encode(const std::vector<unsigned char>& bytes);

}  // namespace rag6d
