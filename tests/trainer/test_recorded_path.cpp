// test_recorded_path.cpp — training records name files relative to the working directory, or by
// name and content hash, never by an absolute path (trainer/recorded_path.h).
#include "tests/test_data.h"
#include "trainer/recorded_path.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using flow::train::file_hash;
using flow::train::recorded_command;
using flow::train::recorded_path;

namespace {

void write(const fs::path& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

bool under(const fs::path& path, const fs::path& folder) {
  const fs::path relative = fs::weakly_canonical(path).lexically_relative(fs::weakly_canonical(folder));
  return !relative.empty() && *relative.begin() != "..";
}

}  // namespace

TEST_CASE("recorded paths: relative under the working directory, name and hash elsewhere", "[train]") {
  // FNV-1a 64 of "a" is af63dc4c8601ec8c (the function's published test vector).
  const fs::path here = fs::current_path() / "recorded-path-probe.bin";
  write(here, "a");
  CHECK(file_hash(here.string()) == "af63dc4c8601ec8c");
  CHECK(recorded_path(here.string()) == "recorded-path-probe.bin");
  CHECK(recorded_path("some/relative/file.npz") == "some/relative/file.npz");  // as given
  CHECK(recorded_command("flowstep-train train --cache=" + here.string() + " -o out.ckpt --init " + here.string()) ==
        "flowstep-train train --cache=recorded-path-probe.bin -o out.ckpt --init recorded-path-probe.bin");
  fs::remove(here);

  const fs::path dir = testdata::temp_dir();
  if (under(dir, fs::current_path())) {
    WARN("the temporary folder is under the working directory: the elsewhere case is not tested");
    return;
  }
  const fs::path there = dir / "cache.npz";
  write(there, "a");
  CHECK(recorded_path(there.string()) == "cache.npz#fnv1a64=af63dc4c8601ec8c");
  write(there, "b");  // other bytes, another name in the record
  CHECK(recorded_path(there.string()) != "cache.npz#fnv1a64=af63dc4c8601ec8c");
  CHECK(recorded_path((dir / "not-written.ckpt").string()) == "not-written.ckpt");
  CHECK(recorded_path(dir.string()) == dir.filename().string());  // a folder: its name
  CHECK(recorded_command("train -o " + there.string()).find(dir.string()) == std::string::npos);
  fs::remove_all(dir);
}
