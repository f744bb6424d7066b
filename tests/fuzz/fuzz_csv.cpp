// fuzz_csv.cpp — libFuzzer entry point for the clip CSV reader (flow/io/csv.h).
#include "flow/core/error.h"
#include "flow/io/csv.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    flow::parse_clip_csv(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.csv");
  } catch (const flow::Error&) {}
  return 0;
}
