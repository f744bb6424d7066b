// fuzz_npz.cpp — libFuzzer entry point for the NPZ archive reader (libzip) and the .npy parser.
#include "flow/core/error.h"
#include "flow/io/npz.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    for (const auto& [name, array] : flow::read_npz_bytes(bytes, "fuzz.npz")) flow::npy_to_floats(array, name);
  } catch (const flow::Error&) {}
  try {  // the same bytes as a bare .npy (controls.npy)
    flow::npy_to_ints(flow::parse_npy(std::vector<uint8_t>(data, data + size), "fuzz.npy"), "fuzz.npy");
  } catch (const flow::Error&) {}
  return 0;
}
