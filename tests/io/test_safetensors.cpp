// test_safetensors.cpp — the model container: round trips, half-precision widening, corrupted files.
#include "flow/core/error.h"
#include "flow/io/safetensors.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <fstream>

namespace {

std::string temp_file(const std::string& name) { return testdata::temp_dir() + "/" + name; }

// A file from a literal header and data section, for corrupting on purpose.
void write_raw(const std::string& path, const std::string& header, const std::string& data, uint64_t length) {
  std::ofstream out(path, std::ios::binary);
  for (int i = 0; i < 8; ++i) out.put(char((length >> (8 * i)) & 0xff));
  out << header << data;
}
void write_raw(const std::string& path, const std::string& header, const std::string& data) {
  write_raw(path, header, data, header.size());
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void require_error(const std::string& path, const std::string& fragment) {
  try {
    flow::read_safetensors(path);
    FAIL("no error for " << path);
  } catch (const flow::Error& e) {
    const std::string what = e.what();
    CHECK(what.find(path) != std::string::npos);
    CHECK(what.find(fragment) != std::string::npos);
  }
}

}  // namespace

TEST_CASE("safetensors round trip keeps tensors, shapes, dtypes and metadata", "[safetensors]") {
  flow::SafeTensors file;
  file.metadata = {{"format", "test"}, {"note", "ünïcode"}};
  const float a[6] = {1, -2, 3.5f, 1e-20f, -0.0f, 1e30f};
  file.tensors["a"] = flow::tensor_from_floats({2, 3}, a);
  file.tensors["b.scalar"] = flow::tensor_from_floats({}, a + 2);
  file.tensors["c.empty"] = flow::tensor_from_floats({0, 4}, a);
  flow::Tensor bytes;
  bytes.dtype = flow::DType::U8;
  bytes.shape = {3};
  bytes.bytes = {7, 8, 9};
  file.tensors["d"] = bytes;

  const std::string path = temp_file("round.safetensors");
  flow::write_safetensors(path, file);
  const std::string raw = read_bytes(path);
  uint64_t header = 0;
  std::memcpy(&header, raw.data(), 8);
  CHECK((8 + header) % 8 == 0);  // the data section starts aligned

  const flow::SafeTensors back = flow::read_safetensors(path);
  CHECK(back.metadata == file.metadata);
  REQUIRE(back.tensors.size() == 4);
  for (const auto& [name, t] : file.tensors) {
    const flow::Tensor& u = back.tensors.at(name);
    CHECK(u.dtype == t.dtype);
    CHECK(u.shape == t.shape);
    CHECK(u.bytes == t.bytes);
  }
  CHECK(back.tensors.at("b.scalar").size() == 1);
  const std::vector<float> values = flow::tensor_to_floats(back.tensors.at("a"), "a");
  CHECK(std::equal(values.begin(), values.end(), a));
  CHECK_THROWS_AS(flow::tensor_to_floats(back.tensors.at("d"), "d"), flow::Error);
}

TEST_CASE("F16 and BF16 widen exactly and narrow with round-to-nearest-even", "[safetensors]") {
  // Every finite half value survives widening and narrowing unchanged.
  std::vector<float> widened;
  {
    flow::Tensor all;
    all.dtype = flow::DType::F16;
    all.shape = {65536};
    for (int h = 0; h < 65536; ++h) all.bytes.push_back(uint8_t(h & 0xff)), all.bytes.push_back(uint8_t(h >> 8));
    widened = flow::tensor_to_floats(all, "all halves");
    const flow::Tensor narrowed = flow::tensor_from_floats({65536}, widened.data(), flow::DType::F16);
    int mismatches = 0;
    for (int h = 0; h < 65536; ++h) {
      const bool nan = (h & 0x7c00) == 0x7c00 && (h & 0x3ff) != 0;
      if (nan) {
        CHECK(std::isnan(widened[h]));
        continue;
      }
      mismatches += narrowed.bytes[2 * h] != all.bytes[2 * h] || narrowed.bytes[2 * h + 1] != all.bytes[2 * h + 1];
    }
    CHECK(mismatches == 0);
  }
  CHECK(widened[0x3c00] == 1.0f);
  CHECK(widened[0xc000] == -2.0f);
  CHECK(widened[0x7bff] == 65504.0f);
  CHECK(widened[0x0001] == std::ldexp(1.0f, -24));  // the smallest subnormal
  CHECK(std::isinf(widened[0x7c00]));

  const float values[5] = {1.0f + std::ldexp(1.0f, -11), 3.140625f, -1e-3f, 70000.0f, 0.1f};
  const flow::Tensor half = flow::tensor_from_floats({5}, values, flow::DType::F16);
  const std::vector<float> h = flow::tensor_to_floats(half, "half");
  CHECK(h[0] == 1.0f);  // a tie rounds to even
  CHECK(h[1] == 3.140625f);
  CHECK(h[2] == Approx(-1e-3f).epsilon(1e-3));
  CHECK(std::isinf(h[3]));
  const flow::Tensor bf = flow::tensor_from_floats({5}, values, flow::DType::BF16);
  const std::vector<float> b = flow::tensor_to_floats(bf, "bf16");
  CHECK(b[1] == 3.140625f);
  CHECK(b[3] == Approx(70000.0f).epsilon(4e-3));
  CHECK(b[4] == Approx(0.1f).epsilon(4e-3));

  // And through a file.
  flow::SafeTensors file;
  file.tensors["h"] = half;
  file.tensors["b"] = bf;
  const std::string path = temp_file("half.safetensors");
  flow::write_safetensors(path, file);
  const flow::SafeTensors back = flow::read_safetensors(path);
  CHECK(flow::tensor_to_floats(back.tensors.at("h"), "h") == h);
  CHECK(flow::tensor_to_floats(back.tensors.at("b"), "b") == b);
}

TEST_CASE("corrupted safetensors files give flow::Error naming the file", "[safetensors]") {
  const std::string path = temp_file("bad.safetensors");
  const std::string data(16, '\0');  // four F32 zeros

  SECTION("missing file") { require_error(temp_file("does-not-exist.safetensors"), "cannot open"); }
  SECTION("shorter than the header length field") {
    std::ofstream(path, std::ios::binary) << "abc";
    require_error(path, "too short");
  }
  SECTION("header length beyond the file") {
    write_raw(path, R"({"a":{"dtype":"F32","shape":[4],"data_offsets":[0,16]}})", data, 1u << 20);
    require_error(path, "header length");
  }
  SECTION("huge header length") {
    write_raw(path, "{}", "", ~uint64_t(0));
    require_error(path, "header length");
  }
  SECTION("bad JSON") {
    write_raw(path, R"({"a":{"dtype":"F32","shape":[4],)", data);
    require_error(path, "not valid JSON");
  }
  SECTION("header not an object") {
    write_raw(path, "[1, 2]", data);
    require_error(path, "not a JSON object");
  }
  SECTION("bad dtype") {
    write_raw(path, R"({"a":{"dtype":"F31","shape":[4],"data_offsets":[0,16]}})", data);
    require_error(path, "unsupported dtype");
  }
  SECTION("missing field") {
    write_raw(path, R"({"a":{"dtype":"F32","data_offsets":[0,16]}})", data);
    require_error(path, "missing \"shape\"");
  }
  SECTION("negative dimension") {
    write_raw(path, R"({"a":{"dtype":"F32","shape":[-4],"data_offsets":[0,16]}})", data);
    require_error(path, "bad dimension");
  }
  SECTION("offsets beyond the data (truncated file)") {
    write_raw(path, R"({"a":{"dtype":"F32","shape":[8],"data_offsets":[0,32]}})", data);
    require_error(path, "outside");
  }
  SECTION("truncated valid file") {
    flow::SafeTensors file;
    const float v[4] = {1, 2, 3, 4};
    file.tensors["a"] = flow::tensor_from_floats({4}, v);
    flow::write_safetensors(path, file);
    const std::string whole = read_bytes(path);
    std::ofstream(path, std::ios::binary | std::ios::trunc) << whole.substr(0, whole.size() - 5);
    require_error(path, "tensor 'a'");
  }
  SECTION("offsets reversed") {
    write_raw(path, R"({"a":{"dtype":"F32","shape":[4],"data_offsets":[16,0]}})", data);
    require_error(path, "outside");
  }
  SECTION("overlapping tensors") {
    write_raw(path,
              R"({"a":{"dtype":"F32","shape":[3],"data_offsets":[0,12]},)"
              R"("b":{"dtype":"F32","shape":[2],"data_offsets":[8,16]}})",
              data);
    require_error(path, "overlap");
  }
  SECTION("shape times dtype does not match the byte count") {
    write_raw(path, R"({"a":{"dtype":"F16","shape":[4],"data_offsets":[0,16]}})", data);
    require_error(path, "needs 8");
  }
  SECTION("metadata value not a string") {
    write_raw(path, R"({"__metadata__":{"fps":20},"a":{"dtype":"F32","shape":[4],"data_offsets":[0,16]}})", data);
    require_error(path, "metadata 'fps'");
  }
}
