// capture.h — pixels out of the framebuffer: PNG screenshots and video.
//
// Video goes to the `ffmpeg` program (raw RGB frames on a pipe → H.264 MP4) when it is installed,
// else to a numbered PNG sequence in a folder beside the requested path. Writing a file is the
// caller's business for screenshots (encode_png gives the bytes, so the app can write atomically);
// the video recorder writes its own files, each frame to a temporary that is renamed into place.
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

bool have_ffmpeg();  // the `ffmpeg` program is on PATH

struct VideoRecorder {
  std::FILE* ffmpeg = nullptr;  // the pipe, or null for a PNG sequence
  std::string path;             // the .mp4 being written, or the folder of PNG frames
  std::string partial_path;     // ffmpeg writes here; renamed to `path` by finish_video
  int width = 0, height = 0, frames = 0;
};

// Starts a video of width x height frames at fps; throws std::runtime_error when it cannot.
VideoRecorder start_video(const std::string& path, int width, int height, int fps);
void add_video_frame(VideoRecorder& video, const Image& frame);  // frames of another size are refused
std::string finish_video(VideoRecorder& video);  // returns what was written ("" when nothing)

}  // namespace engine
