// test_npz.cpp — .npy/.npz round trips and rejection of corrupt, truncated or unsupported data.
#include "flow/core/error.h"
#include "flow/io/atomic_write.h"
#include "flow/io/npz.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>

namespace {

std::vector<uint8_t> npy_with_header(const std::string& dict, size_t data_bytes) {
  const uint8_t prefix[10] = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0, static_cast<uint8_t>(dict.size()), 0};
  std::vector<uint8_t> out(10 + dict.size() + data_bytes, 0);
  std::memcpy(out.data(), prefix, 10);
  std::memcpy(out.data() + 10, dict.data(), dict.size());
  return out;
}

std::string npy_error(const std::vector<uint8_t>& bytes) {
  try {
    flow::parse_npy(bytes, "a.npz: x");
  } catch (const flow::Error& e) {
    return e.what();
  }
  return "";
}

void write_bytes(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

}  // namespace

TEST_CASE("npz: every supported dtype round-trips through an archive", "[npz]") {
  const std::string path = testdata::temp_dir() + "/round.npz";
  const std::vector<float> f = {1.5f, -2.0f, 3.25f, 0.0f, 1e-8f, 7.0f};
  const std::vector<int64_t> i8 = {-1, 2, int64_t(1) << 40};
  const std::vector<int32_t> i4 = {7, -8};
  const float scalar = 20.0f;
  flow::NpzArchive archive;
  archive["floats"] = flow::npy_from_floats({2, 3}, f.data());
  archive["longs"] = flow::npy_from_ints({3}, i8.data());
  archive["ints"] = flow::npy_from_int32({2, 1}, i4.data());
  archive["bytes"] = flow::npy_from_bytes("{\"a\": 1}");
  archive["fps"] = flow::npy_from_floats({}, &scalar);
  archive["empty"] = flow::npy_from_floats({0, 63}, nullptr);
  flow::NpyArray doubles;
  doubles.dtype = "<f8";
  doubles.shape = {2};
  const double d[2] = {0.1, -1e300};
  doubles.bytes.resize(16);
  std::memcpy(doubles.bytes.data(), d, 16);
  archive["doubles"] = doubles;
  flow::write_npz(path, archive);

  const flow::NpzArchive back = flow::read_npz(path);
  REQUIRE(back.size() == archive.size());
  for (const auto& [name, array] : archive) {
    INFO(name);
    const flow::NpyArray& b = flow::npz_get(back, name, path);
    CHECK(b.dtype == array.dtype);
    CHECK(b.shape == array.shape);
    CHECK(b.bytes == array.bytes);
  }
  CHECK(flow::npy_to_floats(back.at("floats"), "") == f);
  CHECK(flow::npy_to_ints(back.at("longs"), "") == i8);
  CHECK(flow::npy_to_ints(back.at("ints"), "")[1] == -8);
  CHECK(flow::npy_to_floats(back.at("fps"), "") == std::vector<float>{20.0f});
  CHECK(back.at("fps").size() == 1);
  CHECK(flow::npy_to_floats(back.at("doubles"), "")[0] == Approx(0.1f));
  CHECK(flow::npy_to_floats(back.at("bytes"), "")[0] == '{');
  CHECK_THROWS_WITH(flow::npz_get(back, "nope", path), Catch::Contains("round.npz: missing array 'nope'"));
}

TEST_CASE("npz: npy headers are numpy's and data starts 64-byte aligned", "[npz]") {
  const float v[3] = {1, 2, 3};
  const std::vector<uint8_t> bytes = flow::serialize_npy(flow::npy_from_floats({3}, v));
  const std::string header(bytes.begin() + 10, bytes.end() - 12);
  CHECK(header.rfind("{'descr': '<f4', 'fortran_order': False, 'shape': (3,), }", 0) == 0);
  CHECK(header.back() == '\n');
  CHECK((bytes.size() - 12) % 64 == 0);
  CHECK(flow::parse_npy(bytes, "x").shape == std::vector<int64_t>{3});
  // Headers as numpy writes them for other shapes parse too.
  const auto two_d = npy_with_header("{'descr': '<i8', 'fortran_order': False, 'shape': (2, 3), }\n", 48);
  CHECK(flow::parse_npy(two_d, "x").shape == std::vector<int64_t>{2, 3});
  const auto scalar = npy_with_header("{'descr': '<f8', 'fortran_order': False, 'shape': (), }\n", 8);
  CHECK(flow::parse_npy(scalar, "x").size() == 1);
}

TEST_CASE("npz: bad npy headers are rejected with a reason", "[npz]") {
  CHECK_THAT(npy_error({1, 2, 3}), Catch::Contains("a.npz: x: not an npy array"));
  CHECK_THAT(npy_error(npy_with_header("{'descr': '<f4', 'fortran_order': True, 'shape': (2,), }", 8)),
             Catch::Contains("fortran-order arrays are not supported"));
  CHECK_THAT(npy_error(npy_with_header("{'descr': '>f4', 'fortran_order': False, 'shape': (2,), }", 8)),
             Catch::Contains("unsupported dtype '>f4'"));
  CHECK_THAT(npy_error(npy_with_header("{'descr': '<f4', 'shape': (2,), }", 8)),
             Catch::Contains("needs descr, fortran_order and shape"));
  CHECK_THAT(npy_error(npy_with_header("{'descr': '<f4, 'fortran_order': False, 'shape': (2,), }", 8)),
             Catch::Contains("bad npy header"));
  CHECK_THAT(npy_error(npy_with_header("{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }", 12)),
             Catch::Contains("shape needs 8 bytes of data, the file has 12"));
  CHECK_THAT(npy_error(npy_with_header("{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }", 4)),
             Catch::Contains("shape needs 8 bytes"));
  CHECK_THAT(npy_error(npy_with_header(
                 "{'descr': '<f4', 'fortran_order': False, 'shape': (100000000000, 100000000000), }", 4)),
             Catch::Contains("absurd shape"));
  auto lying_length = npy_with_header("{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }", 8);
  lying_length[8] = 0xff;
  lying_length[9] = 0xff;
  CHECK_THAT(npy_error(lying_length), Catch::Contains("truncated npy header"));
  flow::NpyArray text;
  text.dtype = "<U4";
  CHECK_THROWS_WITH(flow::npy_to_floats(text, "t.npz: names"),
                    Catch::Contains("t.npz: names: dtype '<U4' is not numeric"));
}

TEST_CASE("npz: truncated, corrupted and non-zip archives are rejected", "[npz]") {
  const std::string dir = testdata::temp_dir();
  const std::string good = dir + "/good.npz";
  std::vector<float> data(1000);
  for (size_t k = 0; k < data.size(); ++k) data[k] = static_cast<float>(k);
  flow::NpzArchive archive;
  archive["markers"] = flow::npy_from_floats({1000}, data.data());
  flow::write_npz(good, archive);
  const std::string bytes = flow::read_file(good);

  const std::string truncated = dir + "/truncated.npz";
  write_bytes(truncated, bytes.substr(0, bytes.size() / 2));
  CHECK_THROWS_WITH(flow::read_npz(truncated), Catch::Contains("truncated.npz: not a readable npz archive"));

  const std::string corrupted = dir + "/corrupted.npz";
  std::string flipped = bytes;
  flipped[bytes.size() / 3] ^= 0x55;  // inside the member's data: the CRC no longer matches
  write_bytes(corrupted, flipped);
  CHECK_THROWS_AS(flow::read_npz(corrupted), flow::Error);

  const std::string text = dir + "/text.npz";
  write_bytes(text, "this is not a zip file at all");
  CHECK_THROWS_WITH(flow::read_npz(text), Catch::Contains("text.npz: not a readable npz archive"));
  CHECK_THROWS_WITH(flow::read_npz(dir + "/missing.npz"), Catch::Contains("missing.npz"));
  CHECK(flow::read_npz(good).size() == 1);  // the original is fine
}

TEST_CASE("npz: writing is atomic and replaces an existing file", "[npz]") {
  const std::string path = testdata::temp_dir() + "/atomic.npz";
  const float one = 1, two = 2;
  flow::NpzArchive a;
  a["v"] = flow::npy_from_floats({}, &one);
  flow::write_npz(path, a);
  a["v"] = flow::npy_from_floats({}, &two);
  flow::write_npz(path, a);
  CHECK(flow::npy_to_floats(flow::read_npz(path).at("v"), "")[0] == 2.0f);
  for (const auto& entry : std::filesystem::directory_iterator(testdata::temp_dir()))
    CHECK(entry.path().string().find("atomic.npz.tmp") == std::string::npos);
  CHECK_THROWS_AS(flow::write_npz("/nonexistent-dir/x.npz", a), flow::Error);
}
