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
// each PNG frame to a temporary that is renamed.
#pragma once
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace engine {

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
  std::string partial_path;     // ffmpeg writes here; renamed to `path` by finish_video
  int width = 0, height = 0, fps = 60;
  int frames = 0;           // written (a frame repeated to fill time counts each time)
  int captures = 0;         // frames given to add_video_frame
  double first_time = 0.0;  // capture time of the first frame, seconds
};

// Starts a video of width x height frames at fps; throws std::runtime_error naming the path when it
// cannot (no ffmpeg for a video file, a folder that cannot be made, ffmpeg failing to start).
VideoRecorder start_video(const std::string& path, int width, int height, int fps);
// `time_s`: when the frame was captured, on any clock in seconds (the first frame is the video's 0).
// Frames smaller than the video are refused.
void add_video_frame(VideoRecorder& video, const Image& frame, double time_s);
// Closes the video; returns what was written ("" when nothing). Throws std::runtime_error naming the
// path when ffmpeg failed (the partial file is removed).
std::string finish_video(VideoRecorder& video);

}  // namespace engine
