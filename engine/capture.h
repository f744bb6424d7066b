// capture.h — pixels out of the framebuffer: PNG screenshots and video.
//
// Video goes to the `ffmpeg` program (raw RGB frames on a pipe → H.264) for a file path, or — an
// explicit choice — to a numbered PNG sequence when the path ends in '/' (a folder). A video asked
// for without ffmpeg installed fails with a message that says so; there is no silent fallback.
// Timing: each frame comes with the time it was captured, and the recorder places frames on the
// video's fixed rate (repeating or dropping a frame as the capture times say), so N seconds of
// capture make N seconds of video whatever rate the frames arrived at. Writing a file is the
// caller's business for screenshots (encode_png gives the bytes, so the app can write atomically);
// the video recorder writes its own files: ffmpeg into a partial file renamed into place at the end,
// each PNG frame through the file writer the app sets (set_file_writer: flowstep's one temporary-file
// scheme, flow/io/atomic_write.h), or else to "<frame>.tmp-<pid>" renamed into place and removed on
// any failure. A recorder that fails (a full disk, ffmpeg gone) removes its partial file and throws
// CaptureError saying why.
#pragma once
#include <cstdint>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace engine {

// What a recording could not do, for the user (a path, and why): not a programming error.
struct CaptureError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Writes a whole file so that a failure leaves neither a partial file nor a temporary; throws on failure.
using FileWriter = std::function<void(const std::string& path, const std::vector<std::uint8_t>& bytes)>;
void set_file_writer(FileWriter writer);  // for PNG frames; the app sets it once

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // top row first, 3 bytes per pixel
};

// Reads a rectangle of the current framebuffer (x, y from the top-left, like ImGui).
Image read_framebuffer(int x, int y, int width, int height, int framebuffer_height);
std::vector<std::uint8_t> encode_png(const Image& image);

bool have_ffmpeg();                                  // the `ffmpeg` program is on PATH
bool is_png_sequence_path(const std::string& path);  // ends in '/'

struct VideoRecorder {
  std::FILE* ffmpeg = nullptr;  // the pipe, or null for a PNG sequence
  std::string path;             // the video being written, or the folder of PNG frames
  std::string partial_path;     // "<path>.tmp-<pid>.<ext>": ffmpeg writes here; renamed to `path` by finish_video
  int width = 0, height = 0, fps = 60;
  int frames = 0;           // written (a frame repeated to fill time counts each time)
  int captures = 0;         // frames given to add_video_frame
  double first_time = 0.0;  // capture time of the first frame, seconds
};

// Starts a video of width x height frames at fps; throws CaptureError naming the path when it cannot
// (no ffmpeg for a video file, a folder that cannot be made, a partial file that cannot be created,
// ffmpeg failing to start).
VideoRecorder start_video(const std::string& path, int width, int height, int fps);
// `time_s`: when the frame was captured, on any clock in seconds (the first frame is the video's 0).
// Frames smaller than the video are refused. Throws CaptureError, the recorder closed and its partial
// file removed, when a frame cannot be written (ffmpeg stopped, the disk is full).
void add_video_frame(VideoRecorder& video, const Image& frame, double time_s);
// Closes the video; returns what was written ("" when nothing). Throws CaptureError naming the path
// when ffmpeg failed (the partial file is removed).
std::string finish_video(VideoRecorder& video);

}  // namespace engine
