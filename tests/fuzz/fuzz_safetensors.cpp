// fuzz_safetensors.cpp — libFuzzer entry point for the safetensors container and the model loader.
#include "flow/core/error.h"
#include "flow/io/safetensors.h"
#include "flow/model/model_file.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const flow::SafeTensors file =
        flow::parse_safetensors(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.safetensors");
    for (const auto& [name, tensor] : file.tensors) {
      try {
        flow::tensor_to_floats(tensor, name);
      } catch (const flow::Error&) {}
    }
    flow::model_from_safetensors(file, "fuzz.safetensors");
  } catch (const flow::Error&) {}
  return 0;
}
