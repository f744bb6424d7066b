// test_viewer_capture.cpp — recording that cannot be written (issue 40): a disk that refuses the
// PNG frames, an ffmpeg that dies at once. Each run fails with one line saying why, exit 1 (not 141
// from SIGPIPE, not "internal error"), and leaves no temporary or partial file behind.
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;

// `flowstep view ARGS` under bash with `setup` run first (a ulimit, a PATH); its exit status and output.
int run_view(const std::string& setup, const std::string& arguments, std::string& log) {
  const std::string log_path = testdata::temp_dir() + "/capture.log";
  const std::string command = "bash -c '" + setup + "; exec \"" + FLOWSTEP_EXE + "\" view --size 640x480 --msaa 0 " +
                              arguments + "' > " + log_path + " 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream in(log_path);
  log.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::string> names_in(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  return names;
}

}  // namespace

TEST_CASE("a PNG frame the disk refuses stops the run with the reason and no temporary", "[viewer][capture]") {
  const std::string dir = testdata::temp_dir() + "/frames_full";
  fs::remove_all(dir);
  // Files of at most 8 blocks of 512 bytes (a 640x480 frame is larger); SIGXFSZ ignored, so the
  // write fails with EFBIG as a full disk fails with ENOSPC.
  std::string log;
  CHECK(run_view("ulimit -f 8; trap \"\" XFSZ", "--frames 5 --video " + dir + "/", log) == 1);
  CHECK_THAT(log, Catch::Contains("frame_00000.png") && Catch::Contains("File too large"));
  CHECK_THAT(log, !Catch::Contains("internal error"));
  for (const std::string& name : names_in(dir)) CHECK(name.find(".tmp-") == std::string::npos);
}

TEST_CASE("an ffmpeg that dies is reported, not a silent exit 141", "[viewer][capture]") {
  const std::string dir = testdata::temp_dir() + "/dead_ffmpeg";
  fs::remove_all(dir);
  fs::create_directories(dir + "/bin");
  std::ofstream(dir + "/bin/ffmpeg") << "#!/bin/sh\necho 'ffmpeg: cannot open the output' >&2\nexit 1\n";
  fs::permissions(dir + "/bin/ffmpeg", fs::perms::owner_all);
  std::string log;
  CHECK(run_view("PATH=" + dir + "/bin:$PATH", "--frames 30 --video " + dir + "/out.mp4", log) == 1);
  CHECK_THAT(log, Catch::Contains("out.mp4: ffmpeg stopped taking frames") ||
                      Catch::Contains("out.mp4: ffmpeg failed (a full disk?); nothing written"));
  CHECK_THAT(log, !Catch::Contains("internal error"));
  CHECK_FALSE(fs::exists(dir + "/out.mp4"));
  for (const auto& entry : fs::directory_iterator(dir))  // no "out.mp4.tmp-<pid>.mp4" left
    CHECK(entry.path().filename().string().rfind("out.mp4.tmp-", 0) == std::string::npos);
}
