// load_error.h — the error a model file with one edit gives when loaded: written to a temporary
// file and loaded as a user would; the message must name that file. Empty when it loads.
#pragma once
#include "flow/core/error.h"
#include "flow/model/model_file.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <string>

namespace testdata {

inline std::string load_error(const flow::SafeTensors& file) {
  const std::string path = temp_dir() + "/edited.safetensors";
  flow::write_safetensors(path, file);
  try {
    flow::load_model(path);
  } catch (const flow::Error& e) {
    const std::string what = e.what();
    CHECK(what.find(path) != std::string::npos);
    return what;
  }
  return "";
}

}  // namespace testdata
