// Reading back a .npy file's layout (numpy.lib.format, version 1.0), for the tests of
// timeseries.npy.
#pragma once

#include <cstddef>
#include <string>

namespace legsync::test {

/// Where the data of the .npy file `bytes` start: after the 10-byte prefix (magic, version,
/// the header's length as 2 little-endian bytes) and the header. 0 when `bytes` is too short to
/// hold the prefix.
inline std::size_t npy_data_offset(const std::string& bytes) {
  if (bytes.size() < 10) return 0;
  return 10 + static_cast<unsigned char>(bytes[8]) + 256u * static_cast<unsigned char>(bytes[9]);
}

}  // namespace legsync::test
