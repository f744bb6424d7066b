// npz.h — numpy .npy arrays and .npz archives (a zip of .npy files), read and written with libzip.
//
// Supported: little-endian '<f4' '<f8' '<i4' '<i8' '|u1' '|b1', C order (fortran_order False),
// any rank (rank 0 = a scalar). Reading checks the magic, header, shape and byte count, and the limits
// of flow/io/limits.h before inflating, and throws flow::Error naming the archive, the member and the
// problem. Writing is atomic.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace flow {

struct NpyArray {
  std::string dtype;           // numpy descr: "<f4", "<f8", "<i4", "<i8", "|u1", "|b1"
  std::vector<int64_t> shape;  // empty for a scalar
  std::vector<uint8_t> bytes;  // raw little-endian data, C order
  int64_t size() const;        // number of elements
};

using NpzArchive = std::map<std::string, NpyArray>;  // member name without ".npy"

NpzArchive read_npz(const std::string& path);
NpzArchive read_npz_bytes(const std::string& bytes, const std::string& path);  // an archive in memory
void write_npz(const std::string& path, const NpzArchive& archive);

NpyArray parse_npy(const std::vector<uint8_t>& file, const std::string& where);  // one .npy file
std::vector<uint8_t> serialize_npy(const NpyArray& array);

// Conversions (any numeric dtype in; throw flow::Error with `where` on a non-numeric dtype).
std::vector<float> npy_to_floats(const NpyArray& array, const std::string& where);
std::vector<int64_t> npy_to_ints(const NpyArray& array, const std::string& where);
NpyArray npy_from_floats(std::vector<int64_t> shape, const float* data);
NpyArray npy_from_ints(std::vector<int64_t> shape, const int64_t* data);   // "<i8"
NpyArray npy_from_int32(std::vector<int64_t> shape, const int32_t* data);  // "<i4"
NpyArray npy_from_bytes(const std::string& bytes);                         // "|u1", 1-D

// Looks up a member or throws "<path>: missing array '<name>'".
const NpyArray& npz_get(const NpzArchive& archive, const std::string& name, const std::string& path);

}  // namespace flow
