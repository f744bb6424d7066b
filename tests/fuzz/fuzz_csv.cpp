// fuzz_csv.cpp — libFuzzer entry point for the clip CSV reader (flow/io/csv.h), then the clip loader
// on the same bytes (flow/exchange/clip_io.h: the frame rate from the time column within 1-1000 fps,
// the values' bounds, resampling within the frame limit), as `flowstep import --fps 20` reads it.
#include "flow/core/error.h"
#include "flow/exchange/clip_io.h"
#include "flow/io/csv.h"

#include <unistd.h>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    flow::parse_clip_csv(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.csv");
  } catch (const flow::Error&) {
    return 0;  // the loader would refuse it the same way
  }
  static const std::string path = "/tmp/fuzz_csv-" + std::to_string(::getpid()) + ".csv";
  if (std::FILE* file = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, file);
    std::fclose(file);
    try {
      flow::LoadOptions to_20;
      to_20.fps = 20;
      flow::load_clip(path, to_20);
    } catch (const flow::Error&) {}
    std::remove(path.c_str());
  }
  return 0;
}
