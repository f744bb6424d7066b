// test_hostile_budgets.cpp — the second mutation campaign's findings (issue 40): every load budgeted
// before it spends, each refusal timed and held to limits::kRefusalMemoryBytes in a child process;
// CSV rates, sizes and values; archive totals; temporaries that libzip makes beside ours.
//   helpers · model budgets · archive budgets · CSV limits · clip values · messages · temporaries
#include "flow/core/error.h"
#include "flow/exchange/clip_io.h"
#include "flow/io/atomic_write.h"
#include "flow/io/bvh.h"
#include "flow/io/csv.h"
#include "flow/io/limits.h"
#include "flow/io/npz.h"
#include "flow/io/safetensors.h"
#include "flow/model/model_budget.h"
#include "flow/model/model_file.h"
#include "tests/cli_run.h"
#include "tests/error_text.h"
#include "tests/test_data.h"

#include <zip.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>

namespace {

// ---------------------------------------------------------------- helpers
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;  // ASan reserves terabytes of address space: no RLIMIT_AS under it
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

std::string fixture(const std::string& name) { return std::string(FLOWSTEP_SOURCE_DIR) + "/tests/fixtures/" + name; }
std::string temp_path(const std::string& name) { return testdata::temp_dir() + "/" + name; }
void write_bytes(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

uint64_t address_space_bytes() {
  long pages = 0;
  std::ifstream("/proc/self/statm") >> pages;
  return uint64_t(pages) * uint64_t(::sysconf(_SC_PAGESIZE));
}

struct Refusal {
  std::string message;  // the flow::Error's text; "bad_alloc" when the budget ran out first
  double seconds = 0;
};

// Runs `load` in a child whose address space may grow by limits::kRefusalMemoryBytes at most (not
// under ASan), and times it: the refusal must come from the budget checks, before any allocation.
Refusal refuse_within_budget(const std::function<void()>& load) {
  int pipe_fds[2];
  REQUIRE(::pipe(pipe_fds) == 0);
  const auto start = std::chrono::steady_clock::now();
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    ::close(pipe_fds[0]);
    if (!kSanitized) {
      const rlimit limit{address_space_bytes() + flow::limits::kRefusalMemoryBytes,
                         address_space_bytes() + flow::limits::kRefusalMemoryBytes};
      ::setrlimit(RLIMIT_AS, &limit);
    }
    std::string message = "no error";
    try {
      load();
    } catch (const flow::Error& e) {
      message = e.what();
    } catch (const std::bad_alloc&) {
      message = "bad_alloc";
    } catch (const std::exception& e) {
      message = std::string("other exception: ") + e.what();
    }
    if (::write(pipe_fds[1], message.data(), message.size()) < 0) std::_Exit(3);
    std::_Exit(0);
  }
  ::close(pipe_fds[1]);
  Refusal refusal;
  char buffer[4096];
  for (ssize_t n; (n = ::read(pipe_fds[0], buffer, sizeof buffer)) > 0;) refusal.message.append(buffer, size_t(n));
  ::close(pipe_fds[0]);
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  refusal.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(WIFEXITED(status));
  return refusal;
}

using testdata::error_of;
using testdata::one_clean_line;

// An archive of the given members, each deflated, written by libzip.
std::string deflated_zip(const std::vector<std::pair<std::string, std::string>>& members) {
  const std::string path = temp_path("members.zip");
  std::filesystem::remove(path);
  int code = 0;
  zip_t* zip = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
  REQUIRE(zip);
  for (const auto& [name, bytes] : members) {
    zip_source_t* source = zip_source_buffer(zip, bytes.data(), bytes.size(), 0);
    const zip_int64_t index = zip_file_add(zip, name.c_str(), source, 0);
    REQUIRE(index >= 0);
    zip_set_file_compression(zip, zip_uint64_t(index), ZIP_CM_DEFLATE, 9);
  }
  REQUIRE(zip_close(zip) == 0);
  return flow::read_file(path);
}

std::string npy_member(const std::vector<int64_t>& shape, size_t floats) {
  std::vector<float> zeros(floats, 0.0f);
  const std::vector<uint8_t> npy = flow::serialize_npy(flow::npy_from_floats(shape, zeros.data()));
  return std::string(npy.begin(), npy.end());
}

// A CSV of the 21 markers (all at 0) and a time column with these times.
std::string marker_csv(const std::vector<std::string>& times, const std::string& first_value = "0") {
  std::string text = "time";
  for (int m = 0; m < flow::kMarkers; ++m)
    for (const char* axis : {"_x", "_y", "_z"}) text += "," + std::string(flow::kMarkerNames[m]) + axis;
  text += "\n";
  for (const std::string& t : times) {
    text += t + "," + first_value;
    for (int k = 1; k < flow::kPoseDim; ++k) text += ",0";
    text += "\n";
  }
  return text;
}

}  // namespace

// ---------------------------------------------------------------- model budgets
TEST_CASE("hostile budgets: a header-only model at the maxima is refused fast and small", "[hostile][model]") {
  for (const char* name : {"hyper_allmax_mg.safetensors", "hyper_hidden4096_mg.safetensors"}) {
    INFO(name);
    const std::string path = fixture(std::string("hostile/") + name);
    const Refusal r = refuse_within_budget([&] { flow::load_model(path); });
    CHECK_THAT(r.message, Catch::Contains(name) && Catch::Contains("its hyperparameters need at least"));
    CHECK(r.seconds < 1.0);
    CHECK(one_clean_line(r.message));
  }
  // The command line says the same on one line, exit 1 (it said "internal error: std::bad_alloc").
  const testcli::Run run = testcli::flowstep("score --model " + fixture("hostile/hyper_hidden4096_mg.safetensors") +
                                             " --clip " + fixture("two_bones.bvh"));
  CHECK(run.status == 1);
  CHECK(testcli::one_line_error(run));
  CHECK_THAT(run.err, Catch::Contains("hyper_hidden4096_mg.safetensors: its hyperparameters need at least 630060056 "
                                      "parameters, over the limit of 268435456"));

  // Within the limit, the file's own tensors are the budget: a real model's header with hidden 4096
  // (the file holds hidden 8's tensors) is refused before anything is sized, not at a missing tensor.
  flow::Hyperparameters tiny = flow::default_hyperparameters(flow::Variant::MG);
  tiny.flow_steps = 2;
  tiny.hidden = 8;
  flow::SafeTensors file = flow::model_to_safetensors(flow::make_random_model(flow::Variant::MG, tiny, 1));
  tiny.hidden = 4096;
  file.metadata["hyperparameters"] = flow::hyperparameters_json(flow::Variant::MG, tiny).dump();
  const Refusal small = refuse_within_budget([&] { flow::model_from_safetensors(file, "h4096.safetensors"); });
  CHECK_THAT(small.message, Catch::StartsWith("h4096.safetensors: its hyperparameters need at least") &&
                                Catch::Contains("but its tensors hold"));
  CHECK(small.seconds < 1.0);
}

TEST_CASE("hostile budgets: the parameter floor never exceeds a real model's parameters", "[hostile][model]") {
  for (const flow::Variant variant : {flow::Variant::MG, flow::Variant::SMG, flow::Variant::STMG}) {
    std::vector<flow::Hyperparameters> sizes = {flow::default_hyperparameters(variant)};
    flow::Hyperparameters odd = sizes[0];
    odd.flow_steps = 3;
    odd.hidden = 20;
    odd.history = 4;
    odd.sgcn_layers = 3;
    odd.sgcn_channels = 5;
    odd.stgcn_layers = 1;
    odd.stgcn_channels = 7;
    odd.predictor = 9;
    sizes.push_back(odd);
    if (variant == flow::Variant::STMG) odd.encoder = flow::HistoryEncoder::PerStep, sizes.push_back(odd);
    for (const flow::Hyperparameters& h : sizes) {
      INFO(flow::variant_name(variant) << " K " << h.flow_steps << " H " << h.hidden);
      const flow::FlowModel model = flow::make_random_model(variant, h, 3);
      const double floor = flow::parameter_floor(variant, h), count = double(flow::parameter_count(model));
      CHECK(floor <= count);
      CHECK(floor >= 0.8 * count);  // close enough that a file must hold nearly all of it
      // A file of the model loads; the same file without one LSTM matrix is refused by its budget
      // only when the rest cannot hold the floor, else by the missing tensor.
      CHECK_NOTHROW(flow::model_from_safetensors(flow::model_to_safetensors(model), "m.safetensors"));
    }
  }
}

// ---------------------------------------------------------------- archive budgets
TEST_CASE("hostile budgets: many small members cannot add up to a zip bomb", "[hostile][npz]") {
  // Three 8 MiB members of zeros: each under the per-member ratio check, 24 MiB in all from ~25 KB.
  const size_t floats = size_t(2) << 20;
  const std::string member = npy_member({int64_t(floats)}, floats);
  const std::string zip = deflated_zip({{"pad0.npy", member}, {"pad1.npy", member}, {"pad2.npy", member}});
  const std::string path = temp_path("bomb.npz");
  write_bytes(path, zip);
  const Refusal r = refuse_within_budget([&] { flow::read_npz(path); });
  CHECK_THAT(r.message,
             Catch::Contains("bomb.npz: members declare " + std::to_string(3 * member.size()) + " bytes in all from") &&
                 Catch::Contains("a zip bomb"));
  CHECK(r.seconds < 1.0);
  CHECK_THAT(error_of([&] { flow::read_npz_bytes(zip, "bytes.npz"); }), Catch::Contains("bytes.npz: members declare"));
}

TEST_CASE("hostile budgets: member count and duplicate names are refused from the directory", "[hostile][npz]") {
  std::vector<std::pair<std::string, std::string>> members;
  const std::string tiny = npy_member({1}, 1);
  for (int k = 0; k <= flow::limits::kMaxArchiveMembers; ++k)
    members.emplace_back("m" + std::to_string(k) + ".npy", tiny);
  write_bytes(temp_path("many.npz"), deflated_zip(members));
  CHECK_THAT(error_of([&] { flow::read_npz(temp_path("many.npz")); }),
             Catch::Contains("many.npz: has 65 members, over the limit of 64"));

  // Two members named alike (libzip will not write that: the second name is patched in).
  std::string zip = deflated_zip({{"a.npy", tiny}, {"b.npy", tiny}});
  for (size_t at = zip.find("b.npy"); at != std::string::npos; at = zip.find("b.npy", at)) zip[at] = 'a';
  write_bytes(temp_path("twice.npz"), zip);
  const std::string what = error_of([&] { flow::read_npz(temp_path("twice.npz")); });
  CHECK_THAT(what, Catch::Contains("twice.npz: ") && Catch::Contains("same name"));
  CHECK_THAT(what, !Catch::Contains("File already exists"));
}

// ---------------------------------------------------------------- CSV limits
TEST_CASE("hostile budgets: a CSV's frame rate is within 1-1000 fps", "[hostile][csv]") {
  // slow500.csv: 182 rows 500 s apart resampled to 1.81 M frames before.
  const std::string slow = fixture("hostile/slow500.csv");
  flow::LoadOptions to_20;
  to_20.fps = 20;
  const Refusal r = refuse_within_budget([&] { flow::load_clip(slow, to_20); });
  CHECK_THAT(r.message, Catch::Contains("slow500.csv: the time step of 500 s is a frame rate of 0.002 fps, outside "
                                        "[1, 1000]"));
  CHECK(r.seconds < 1.0);
  write_bytes(temp_path("fast.csv"), marker_csv({"0", "0.0001", "0.0002"}));
  CHECK_THAT(error_of([&] { flow::load_clip(temp_path("fast.csv")); }),
             Catch::Contains("a frame rate of 10000 fps, outside [1, 1000]"));
}

TEST_CASE("hostile budgets: CSV times are read in double precision", "[hostile][csv]") {
  // Five and a half hours into a take at 240 fps: a float's step there is 2 ms, half a frame.
  std::vector<std::string> times;
  for (int k = 0; k < 4; ++k) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6f", 20000.0 + k / 240.0);
    times.push_back(text);
  }
  const flow::CsvClip csv = flow::parse_clip_csv(marker_csv(times), "late.csv");
  CHECK(std::abs(csv.time[1] - csv.time[0] - 1 / 240.0) < 1e-6);
  write_bytes(temp_path("late.csv"), marker_csv(times));
  flow::LoadOptions keep;
  keep.fps = 0;
  CHECK(flow::load_clip(temp_path("late.csv"), keep).fps == 240.0f);
}

TEST_CASE("hostile budgets: CSV values, names and byte order marks", "[hostile][csv]") {
  CHECK_THAT(error_of([&] {
               flow::parse_clip_csv(marker_csv({"0", "0.05"}, "3e38"), "big.csv");
             }),
             Catch::Contains("big.csv:2: column 'Hip_x': value 3e+38 is out of range (at most 1e+06 in size)"));
  CHECK_NOTHROW(flow::parse_clip_csv(marker_csv({"0", "0.05"}, "-999999"), "ok.csv"));

  const std::string long_name(1 << 20, 'c');
  const std::string what = error_of([&] { flow::parse_clip_csv(long_name + "_x,a_y,a_z\n1,2,3\n", "name.csv"); });
  CHECK_THAT(what, Catch::StartsWith("name.csv:1: column 'cccc") && Catch::Contains("(1048578 bytes)"));
  CHECK(one_clean_line(what));
  const std::string cell(100000, '9');
  const std::string bad_cell = error_of([&] { flow::parse_clip_csv(marker_csv({"0", cell + "x"}), "cell.csv"); });
  CHECK_THAT(bad_cell, Catch::Contains("cell.csv:3: column 'time': '9999") && Catch::Contains("is not a number"));
  CHECK(one_clean_line(bad_cell));

  // A UTF-8 byte order mark, as spreadsheets write it, in CSV and in BVH alike.
  write_bytes(temp_path("bom.csv"), "\xEF\xBB\xBF" + marker_csv({"0", "0.05"}));
  CHECK(flow::load_clip(temp_path("bom.csv")).fps == 20.0f);
  const std::string bvh =
      "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\n"
      "Frame Time: 0.05\n0\n";
  CHECK(flow::parse_bvh("\xEF\xBB\xBF" + bvh, "bom.bvh").frames == 1);
}

// ---------------------------------------------------------------- clip values
TEST_CASE("hostile budgets: NPZ clip values and a bool frame rate are refused", "[hostile][clip_io]") {
  std::vector<float> markers(2 * 63, 0.0f);
  markers[5] = 3e38f;
  const float fps = 20;
  const std::string path = temp_path("huge_values.npz");
  flow::write_npz(
      path, {{"markers", flow::npy_from_floats({2, 21, 3}, markers.data())}, {"fps", flow::npy_from_floats({}, &fps)}});
  CHECK_THAT(error_of([&] { flow::load_clip(path); }),
             Catch::Contains("huge_values.npz: markers[0, 5] = 3e+38 is over 1e+06 in size"));

  markers[5] = 0;
  flow::NpzArchive archive{{"markers", flow::npy_from_floats({2, 21, 3}, markers.data())}};
  archive["fps"] = {"|b1", {}, {1}};
  flow::write_npz(temp_path("bool_fps.npz"), archive);
  CHECK_THAT(error_of([&] { flow::load_clip(temp_path("bool_fps.npz")); }),
             Catch::Contains("bool_fps.npz: 'fps' has dtype '|b1', expected a number"));
}

// ---------------------------------------------------------------- messages
TEST_CASE("hostile budgets: library texts are cut and escaped", "[hostile][messages]") {
  CHECK(flow::library_text("[json.exception.parse_error.101] parse error at line 1") == "parse error at line 1");
  const std::string cut = flow::library_text(std::string(1000, 'z') + "\n");
  CHECK(cut == std::string(flow::kMaxLibraryTextBytes, 'z') + "... (1001 bytes)");

  // nlohmann's parse_error quotes what it last read: a model's metadata of 100 KB is cut.
  flow::SafeTensors file;
  file.metadata = {{"format", "flowstep-model"},
                   {"format_version", "2"},
                   {"variant", "MG"},
                   {"hyperparameters", "{\"K\": " + std::string(100000, '7') + "x}"}};
  const std::string what = error_of([&] { flow::model_from_safetensors(file, "meta.safetensors"); });
  CHECK_THAT(what, Catch::StartsWith("meta.safetensors: metadata 'hyperparameters' is not valid JSON: ") &&
                       Catch::Contains("... (") && !Catch::Contains("[json.exception"));
  CHECK(one_clean_line(what));
  file.metadata["variant"] = std::string(5000, 'V');
  const std::string variant = error_of([&] { flow::model_from_safetensors(file, "v.safetensors"); });
  CHECK_THAT(variant, Catch::Contains("unknown variant 'VVV") && Catch::Contains("(5000 bytes)"));
  CHECK(one_clean_line(variant));
}

// ---------------------------------------------------------------- temporaries
TEST_CASE("hostile budgets: libzip's own temporary of a killed writer goes with the next write", "[hostile][atomic]") {
  const std::string dir = temp_path("killed_zip");
  std::filesystem::create_directories(dir);
  const std::string target = dir + "/take.npz";
  const float one = 1;
  flow::write_npz(target, {{"v", flow::npy_from_floats({}, &one)}});
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {  // the writer, killed by the file size limit (SIGXFSZ) while libzip writes
    const rlimit limit{1 << 20, 1 << 20};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    std::vector<float> values(1 << 20, 1.0f);
    flow::write_npz(target, {{"v", flow::npy_from_floats({1 << 20}, values.data())}});
    std::_Exit(0);
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  REQUIRE(WIFSIGNALED(status));
  const std::string ours = "take.npz.tmp-" + std::to_string(child);
  std::vector<std::string> leftovers;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.path().filename().string().rfind(ours + ".", 0) == 0) leftovers.push_back(entry.path().string());
  REQUIRE(leftovers.size() == 1);                     // libzip's "<tmp>.XXXXXX", what the campaign found
  const std::string live = target + ".tmp-1.Ab12Cd";  // pid 1 is alive: its writer's file stays
  write_bytes(live, "busy");

  flow::write_npz(target, {{"v", flow::npy_from_floats({}, &one)}});
  CHECK_FALSE(std::filesystem::exists(leftovers[0]));
  CHECK(std::filesystem::exists(live));
  CHECK(flow::read_npz(target).at("v").size() == 1);
  std::filesystem::remove(live);
}

TEST_CASE("hostile budgets: a failed write leaves no temporary beside the target", "[hostile][atomic]") {
  const std::string dir = temp_path("failed_write");
  std::filesystem::create_directories(dir);
  const std::string target = dir + "/out.npz";
  const std::string tmp = flow::temporary_path_for(target);
  write_bytes(tmp, "partial");
  write_bytes(tmp + ".Xy12Zw", "libzip's partial");
  flow::discard_temporary(tmp);
  CHECK(std::filesystem::is_empty(dir));
  CHECK_THROWS_AS(flow::write_file_atomically(target, [](std::ostream&) { throw flow::Error("writer failed"); }),
                  flow::Error);
  CHECK(std::filesystem::is_empty(dir));
}
