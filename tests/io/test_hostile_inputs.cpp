// test_hostile_inputs.cpp — what a mutation campaign against the readers found (issue 18), each
// finding rebuilt as a file here: zip bombs, absurd frame rates, unbounded echoes of the input, a
// writer killed before its rename, and the smaller holes (bool markers, 1e308 offsets, "No error").
//   helpers · NPZ size limits · frame rates · echoes · stale temporaries · the smaller holes
#include "flow/core/error.h"
#include "flow/exchange/clip_io.h"
#include "flow/io/atomic_write.h"
#include "flow/io/bvh.h"
#include "flow/io/limits.h"
#include "flow/io/npz.h"
#include "flow/io/safetensors.h"
#include "tests/error_text.h"
#include "tests/test_data.h"

#include <zip.h>
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace {

// ---------------------------------------------------------------- helpers
std::string temp_path(const std::string& name) { return testdata::temp_dir() + "/" + name; }

void write_bytes(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

// A version 1.0 .npy header as numpy writes it, for any shape text ("3, 4").
std::string npy_header(const std::string& dtype, const std::string& shape) {
  std::string dict = "{'descr': '" + dtype + "', 'fortran_order': False, 'shape': (" + shape + "), }";
  dict.append((64 - (10 + dict.size() + 1) % 64) % 64, ' ');
  dict += '\n';
  std::string header = "\x93NUMPY";
  header += {'\x01', '\0', char(dict.size() & 0xff), char(dict.size() >> 8)};
  return header + dict;
}

// A one-member archive written by libzip, the member deflated or stored.
std::string one_member_zip(const std::string& name, const std::string& member, bool deflate) {
  const std::string path = temp_path("member.zip");
  std::filesystem::remove(path);
  int code = 0;
  zip_t* zip = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
  REQUIRE(zip);
  zip_source_t* source = zip_source_buffer(zip, member.data(), member.size(), 0);
  const zip_int64_t index = zip_file_add(zip, name.c_str(), source, 0);
  REQUIRE(index >= 0);
  zip_set_file_compression(zip, zip_uint64_t(index), deflate ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 9);
  REQUIRE(zip_close(zip) == 0);
  return flow::read_file(path);
}

// Rewrites the uncompressed size a one-member archive declares (local header and central directory),
// as a mutant does; the CRC is left alone.
void declare_size(std::string& zip, uint32_t size) {
  const size_t local = zip.find("PK\x03\x04"), central = zip.find("PK\x01\x02");
  REQUIRE(local != std::string::npos);
  REQUIRE(central != std::string::npos);
  for (int i = 0; i < 4; ++i) {
    zip[local + 22 + i] = char((size >> (8 * i)) & 0xff);
    zip[central + 24 + i] = char((size >> (8 * i)) & 0xff);
  }
}

std::string npz_error(const std::string& zip_bytes, const std::string& file_name = "hostile.npz") {
  const std::string path = temp_path(file_name);
  write_bytes(path, zip_bytes);
  try {
    flow::read_npz(path);
  } catch (const flow::Error& e) {
    return e.what();
  }
  return "";
}

using testdata::error_of;
using testdata::one_clean_line;

}  // namespace

// ---------------------------------------------------------------- NPZ size limits
TEST_CASE("hostile: a member declaring gigabytes is refused before anything is inflated", "[hostile][npz]") {
  const float zeros[63] = {};
  const std::vector<uint8_t> npy = flow::serialize_npy(flow::npy_from_floats({1, 21, 3}, zeros));
  std::string zip = one_member_zip("markers.npy", std::string(npy.begin(), npy.end()), true);
  declare_size(zip, 3u << 30);  // 3 GiB, as the campaign's 3 MB mutant
  const std::string what = npz_error(zip);
  CHECK_THAT(what, Catch::Contains("hostile.npz: markers.npy: declares 3221225472 bytes, over the limit of " +
                                   std::to_string(flow::limits::kMaxMemberBytes)));

  // Under the limit but inconsistent with its own header: refused from the header, not after inflating.
  declare_size(zip, 1u << 20);
  CHECK_THAT(npz_error(zip),
             Catch::Contains("markers.npy: shape needs 252 bytes of data, the member declares 1048448"));
}

TEST_CASE("hostile: a zip bomb whose header agrees with its size is refused by its ratio", "[hostile][npz]") {
  // Zeros deflate 1000:1, where motion data compresses 1.1-3x.
  const size_t floats = size_t(17) << 18;  // 17 MiB, just over the ratio check
  std::string member = npy_header("<f4", std::to_string(floats) + ",");
  member.append(floats * 4, '\0');
  const std::string zip = one_member_zip("markers.npy", member, true);
  CHECK(zip.size() < member.size() / 200);
  CHECK_THAT(npz_error(zip),
             Catch::Contains("markers.npy: declares " + std::to_string(member.size()) + " bytes from") &&
                 Catch::Contains("a zip bomb"));
  // The same array stored is an ordinary (large) archive and loads.
  const std::string stored = one_member_zip("markers.npy", member, false);
  write_bytes(temp_path("stored.npz"), stored);
  CHECK(flow::read_npz(temp_path("stored.npz")).at("markers").size() == int64_t(floats));
}

TEST_CASE("hostile: a member inflating past its declared size names the problem", "[hostile][npz]") {
  // The header and declared size say 2 floats; the deflated stream holds 4 ("corrupt member: No error").
  std::string member = npy_header("<f4", "2,");
  const size_t declared = member.size() + 8;
  member.append(16, '\x01');
  std::string zip = one_member_zip("controls.npy", member, true);
  declare_size(zip, uint32_t(declared));
  const std::string what = npz_error(zip);
  CHECK_THAT(what, Catch::Contains("controls.npy: inflates past its declared " + std::to_string(declared) + " bytes"));
  CHECK_THAT(what, !Catch::Contains("No error"));
}

TEST_CASE("hostile: npy headers and shapes are bounded", "[hostile][npz]") {
  std::string dims;
  for (int k = 0; k < 100000; ++k) dims += "1, ";
  const std::string header = npy_header("<f4", dims.substr(0, 40000));  // a 16-bit length fits 40 KB
  std::vector<uint8_t> bytes(header.begin(), header.end());
  bytes.resize(bytes.size() + 4);
  const std::string what = error_of([&] { flow::parse_npy(bytes, "a.npz: x"); });
  CHECK_THAT(what, Catch::Contains("more than 32 dimensions"));
  CHECK(one_clean_line(what));
}

// ---------------------------------------------------------------- frame rates
TEST_CASE("hostile: frame rates outside 1-1000 fps are refused by every reader", "[hostile][clip_io]") {
  const float markers[63] = {};
  for (const float fps : {1e-6f, 1e-30f, 4e-45f, 0.5f, 2000.0f}) {
    INFO(fps);
    flow::NpzArchive archive;
    archive["markers"] = flow::npy_from_floats({1, 21, 3}, markers);
    archive["fps"] = flow::npy_from_floats({}, &fps);
    const std::string path = temp_path("tiny_fps.npz");
    flow::write_npz(path, archive);
    flow::LoadOptions keep;
    keep.fps = 0;  // what `metrics` does: keep the file's own rate
    CHECK_THAT(error_of([&] { flow::load_clip(path, keep); }),
               Catch::Contains("tiny_fps.npz: 'fps' must be one number in [1, 1000]"));
  }
  const std::string bvh = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\n";
  for (const char* time : {"4.9e-324", "0.0001", "1e-6", "2"}) {
    INFO(time);
    const std::string what = error_of([&] { flow::parse_bvh(bvh + "Frame Time: " + time + "\n0\n", "t.bvh"); });
    CHECK_THAT(what, Catch::Contains("t.bvh:9: frame time must be between 0.001 and 1 s"));
  }
  CHECK_THAT(error_of([&] { flow::parse_bvh(bvh + "Frame Time: 4.9e-324\n0\n", "t.bvh"); }),
             Catch::Contains("got 4.94066e-324"));
}

TEST_CASE("hostile: resampling may not grow a clip past the frame limit", "[hostile][clip_io]") {
  // 10,000 frames at 1 fps asked for at 1000 fps would be 10 million frames.
  flow::Clip clip;
  clip.fps = 1;
  clip.markers = Eigen::MatrixXf::Zero(flow::kPoseDim, 10000);
  clip.controls = Eigen::MatrixXf::Zero(flow::kControlDim, 10000);
  const std::string path = temp_path("slow.npz");
  flow::save_clip_npz(path, clip);
  flow::LoadOptions fast;
  fast.fps = 1000;
  CHECK_THAT(error_of([&] { flow::load_clip(path, fast); }),
             Catch::Contains("slow.npz: resampling 10000 frames to 1000 fps gives 9999001, over the limit of 8640000"));
  fast.fps = 0;
  CHECK(flow::load_clip(path, fast).frames() == 10000);
}

// ---------------------------------------------------------------- echoes
TEST_CASE("hostile: errors quote at most 80 bytes of the input, control bytes escaped", "[hostile][bvh]") {
  const std::string huge(10 << 20, 'x');
  const std::string first = error_of([&] { flow::parse_bvh(huge + "\n", "long.bvh"); });
  CHECK_THAT(first, Catch::StartsWith("long.bvh:1: expected 'HIERARCHY', got 'xxxx"));
  CHECK_THAT(first, Catch::EndsWith("...' (10485760 bytes)"));
  CHECK(one_clean_line(first));

  const std::string head = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n";
  const std::string joint_name = error_of([&] { flow::parse_bvh("HIERARCHY\nROOT " + huge + "\n{\n}\n", "j.bvh"); });
  CHECK_THAT(joint_name,
             Catch::StartsWith("j.bvh:4: joint 'xxx") && Catch::EndsWith("...' (10485760 bytes) has no OFFSET"));
  CHECK(one_clean_line(joint_name));
  const std::string channel = error_of([&] { flow::parse_bvh(head + "CHANNELS 1 " + huge + "\n", "c.bvh"); });
  CHECK_THAT(channel, Catch::Contains("expected 1 channel names, got 'xxx"));
  CHECK(one_clean_line(channel));

  const std::string terminal = error_of([&] { flow::parse_bvh("\x1b[2J\x1b]0;pwned\x07\n", "esc.bvh"); });
  CHECK_THAT(terminal, Catch::Contains("got '\\x1b[2J\\x1b]0;pwned\\x07'"));
  CHECK(one_clean_line(terminal));

  CHECK(flow::quote_input("ab") == "'ab'");
  CHECK(flow::quote_input(std::string(81, 'a')) == "'" + std::string(80, 'a') + "...' (81 bytes)");
  CHECK(flow::escape_bytes("a\nb\xff") == "a\\nb\\xff");
}

TEST_CASE("hostile: safetensors errors stay one short line", "[hostile][safetensors]") {
  std::string shape;
  for (int k = 0; k < 100000; ++k) shape += k ? ",1" : "1";
  const std::string many_dims = "{\"w\":{\"dtype\":\"F32\",\"shape\":[" + shape + "],\"data_offsets\":[0,4]}}";
  // A million levels: dumping it whole would overflow the stack.
  const std::string deep = std::string(1000000, '[') + std::string(1000000, ']');
  const std::string nested = "{\"w\":{\"dtype\":\"F32\",\"shape\":[" + deep + "],\"data_offsets\":[0,4]}}";
  const std::string long_name =
      "{\"" + std::string(100000, 'n') + "\":{\"dtype\":\"F32\",\"shape\":[1],\"data_offsets\":[0,4]}}";
  const std::string bad_dtype =
      "{\"w\":{\"dtype\":\"" + std::string(100000, 'd') + "\",\"shape\":[1],\"data_offsets\":[0,4]}}";
  const std::string bad_json = "{\"w\":" + std::string(100000, '7') + "x}";
  for (const std::string* header : {&many_dims, &nested, &long_name, &bad_dtype, &bad_json}) {
    std::string file(8, '\0');
    for (int i = 0; i < 8; ++i) file[i] = char((uint64_t(header->size()) >> (8 * i)) & 0xff);
    file += *header + std::string(4, '\0');
    const std::string what = error_of([&] { flow::parse_safetensors(file, "m.safetensors"); });
    INFO(what.substr(0, 200));
    CHECK_THAT(what, Catch::StartsWith("m.safetensors: "));
    CHECK(one_clean_line(what));
  }
  write_bytes(temp_path("eleven.bytes"), "0123456789a");
  CHECK_THAT(error_of([&] { flow::read_file(temp_path("eleven.bytes"), 10); }),
             Catch::Contains("eleven.bytes: is over the limit of 10 bytes"));
  CHECK(flow::read_file(temp_path("eleven.bytes"), 11) == "0123456789a");
}

// ---------------------------------------------------------------- stale temporaries
TEST_CASE("hostile: a writer killed before its rename leaves nothing the next write keeps", "[hostile][atomic]") {
  const std::string target = temp_path("existing.npz");
  flow::write_file_atomically(target, [](std::ostream& out) { out << "old"; });
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {  // the writer: 10 MB out, then killed where the rename would come
    flow::write_file_atomically(target, [](std::ostream& out) {
      out << std::string(10 << 20, 'n');
      out.flush();
      std::raise(SIGKILL);
    });
    std::_Exit(0);
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  REQUIRE(WIFSIGNALED(status));
  const std::string leftover = target + ".tmp-" + std::to_string(child);
  REQUIRE(std::filesystem::file_size(leftover) == size_t(10) << 20);  // what the campaign found
  CHECK(flow::read_file(target) == "old");                            // the target itself is intact

  // A live writer's temporary (pid 1 always exists) is not touched; the dead one's goes.
  const std::string live = target + ".tmp-1";
  write_bytes(live, "busy");
  flow::write_file_atomically(target, [](std::ostream& out) { out << "new"; });
  CHECK_FALSE(std::filesystem::exists(leftover));
  CHECK(std::filesystem::exists(live));
  CHECK(flow::read_file(target) == "new");
  std::filesystem::remove(live);

  // libzip's writer goes through the same path.
  write_bytes(target + ".tmp-" + std::to_string(child), "stale");
  const float one = 1;
  flow::write_npz(target, {{"v", flow::npy_from_floats({}, &one)}});
  CHECK_FALSE(std::filesystem::exists(leftover));
}

// ---------------------------------------------------------------- the smaller holes
TEST_CASE("hostile: bool and uint8 markers and 1e308 offsets are refused", "[hostile][clip_io][bvh]") {
  for (const char* dtype : {"|b1", "|u1", "<i8"}) {
    INFO(dtype);
    flow::NpzArchive archive;
    const int item = std::string(dtype) == "<i8" ? 8 : 1;
    archive["markers"] = {dtype, {2, 21, 3}, std::vector<uint8_t>(size_t(2 * 63 * item), 1)};
    const float fps = 20;
    archive["fps"] = flow::npy_from_floats({}, &fps);
    const std::string path = temp_path("bool.npz");
    flow::write_npz(path, archive);
    CHECK_THAT(error_of([&] { flow::load_clip(path); }),
               Catch::Contains("bool.npz: 'markers' has dtype '" + std::string(dtype) + "', expected <f4 or <f8"));
  }
  for (const char* offset : {"1e308", "-1e308", "2e6"}) {
    INFO(offset);
    const std::string bvh =
        std::string("HIERARCHY\nROOT a\n{\nOFFSET 0 ") + offset + " 0\n}\nMOTION\nFrames: 0\nFrame Time: 0.1\n";
    CHECK_THAT(error_of([&] { flow::parse_bvh(bvh, "far.bvh"); }),
               Catch::Contains("far.bvh:4: value '" + std::string(offset) + "' is out of range"));
  }
}

TEST_CASE("hostile: the command line refuses tiny frame rates and prints one clean line", "[hostile][cli]") {
  const float markers[63] = {}, fps = 1e-6f;
  const std::string path = temp_path("tiny.npz"), err = temp_path("err.txt");
  flow::write_npz(path,
                  {{"markers", flow::npy_from_floats({1, 21, 3}, markers)}, {"fps", flow::npy_from_floats({}, &fps)}});
  // metrics accepted this file with exit 0; import resampled it into hundreds of GB.
  for (const std::string& command : {"metrics " + path, "import " + path + " -o " + temp_path("out.npz")}) {
    INFO(command);
    CHECK(std::system((std::string(FLOWSTEP_EXE) + " " + command + " > /dev/null 2> " + err).c_str()) != 0);
    const std::string message = flow::read_file(err);
    CHECK_THAT(message, Catch::Contains("tiny.npz: 'fps' must be one number in [1, 1000], got 1e-06"));
    CHECK(std::count(message.begin(), message.end(), '\n') == 1);
  }
  const std::string bvh = temp_path("esc.bvh");
  write_bytes(bvh, "HIERARCHY\nROOT \x1b[31mred\n{\n}\n");
  CHECK(std::system(
            (std::string(FLOWSTEP_EXE) + " import " + bvh + " -o " + temp_path("o.npz") + " 2> " + err).c_str()) != 0);
  const std::string message = flow::read_file(err);
  CHECK_THAT(message, Catch::Contains("joint '\\x1b[31mred' has no OFFSET"));
  CHECK(message.find('\x1b') == std::string::npos);
}

// ---------------------------------------------------------------- fuzz findings
TEST_CASE("hostile: fuzz findings stay fixed", "[hostile][npz]") {
  const std::string dir = std::string(FLOWSTEP_SOURCE_DIR) + "/tests/fixtures/fuzz/";
  // fuzz_npz: a NaN in an f8 array read as integers was cast to int64 (undefined behaviour).
  const std::string nan_path = dir + "npz/nan_as_integer.npy";
  const std::string nan_bytes = flow::read_file(nan_path);
  const flow::NpyArray nan_array = flow::parse_npy(std::vector<uint8_t>(nan_bytes.begin(), nan_bytes.end()), nan_path);
  CHECK_THAT(error_of([&] { flow::npy_to_ints(nan_array, "x.npz: spans"); }),
             Catch::Contains("x.npz: spans: value ") && Catch::Contains("nan at element 0 is not an integer"));
  CHECK(flow::npy_to_floats(nan_array, "x.npz: spans").size() == 6);
}
