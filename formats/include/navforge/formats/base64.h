#pragma once
// Standard base64 (RFC 4648, with padding), as Python's base64.b64encode writes it: the
// encoding of the feature blobs of the R2R release TSV.
#include <string>
#include <string_view>
#include <vector>

namespace navforge {

std::string base64_encode(const void* data, size_t size);
// False on a character outside the alphabet, bad padding or a length not a multiple of 4.
bool base64_decode(std::string_view text, std::vector<unsigned char>* out);

}  // namespace navforge
