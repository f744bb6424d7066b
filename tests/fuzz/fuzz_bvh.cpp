// fuzz_bvh.cpp — libFuzzer entry point for the BVH parser and forward kinematics.
#include "flow/core/error.h"
#include "flow/io/bvh.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const flow::Bvh bvh = flow::parse_bvh(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.bvh");
    if (bvh.joints.size() * size_t(bvh.frames) < 100000) flow::world_positions(bvh);  // FK on what parsed
  } catch (const flow::Error&) {}
  return 0;
}
