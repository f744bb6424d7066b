#include "engine/capture.h"

#include <glad/gl.h>
#include <stb/stb_image_write.h>  // the implementation is Debian's libstb

#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace engine {
namespace {

void append_bytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(context);
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  out->insert(out->end(), bytes, bytes + size);
}

FileWriter& file_writer() {
  static FileWriter writer;
  return writer;
}

// The writer without the app's: the same "<path>.tmp-<pid>" name, removed on every failure.
void write_whole_file(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  if (file_writer()) return file_writer()(path, bytes);
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  out.close();
  const int error = errno;
  std::error_code renamed;
  if (out) std::filesystem::rename(tmp, path, renamed);
  if (!out || renamed) {
    std::remove(tmp.c_str());
    throw CaptureError(path + ": cannot write: " + (renamed ? renamed.message() : std::strerror(error)));
  }
}

// Closes a recorder that failed and removes what it had written; returns the video's path.
std::string abandon_video(VideoRecorder& video) {
  const VideoRecorder closing = video;
  video = {};
  if (closing.ffmpeg) {
    ::pclose(closing.ffmpeg);
    std::error_code ignored;
    std::filesystem::remove(closing.partial_path, ignored);
  }
  return closing.path;
}

}  // namespace

void set_file_writer(FileWriter writer) { file_writer() = std::move(writer); }

Image read_framebuffer(int x, int y, int width, int height, int framebuffer_height) {
  Image image{width, height, std::vector<std::uint8_t>(static_cast<std::size_t>(width) * height * 3)};
  std::vector<std::uint8_t> bottom_up(image.rgb.size());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(x, framebuffer_height - y - height, width, height, GL_RGB, GL_UNSIGNED_BYTE, bottom_up.data());
  const std::size_t row = static_cast<std::size_t>(width) * 3;
  for (int r = 0; r < height; ++r)
    std::copy_n(bottom_up.begin() + (height - 1 - r) * row, row, image.rgb.begin() + r * row);
  return image;
}

std::vector<std::uint8_t> encode_png(const Image& image) {
  std::vector<std::uint8_t> png;
  if (!stbi_write_png_to_func(append_bytes, &png, image.width, image.height, 3, image.rgb.data(), image.width * 3))
    throw std::runtime_error("PNG encoding failed");
  return png;
}

bool have_ffmpeg() { return std::system("command -v ffmpeg > /dev/null 2>&1") == 0; }

bool is_png_sequence_path(const std::string& path) { return !path.empty() && path.back() == '/'; }

VideoRecorder start_video(const std::string& path, int width, int height, int fps) {
  VideoRecorder video;
  video.width = width & ~1;  // H.264 wants even sizes
  video.height = height & ~1;
  video.fps = fps;
  if (is_png_sequence_path(path)) {
    video.path = path.substr(0, path.size() - 1);
    std::error_code error;
    std::filesystem::create_directories(video.path, error);
    if (error) throw CaptureError(video.path + ": cannot make the folder for the PNG frames: " + error.message());
    return video;
  }
  if (!have_ffmpeg())
    throw CaptureError(path +
                       ": cannot record video: ffmpeg is not installed (scripts/install-deps.sh "
                       "installs it); a path ending in '/' records a PNG sequence instead");
  video.path = path;
  const std::string extension = std::filesystem::path(path).extension().string();
  // The writers' one temporary scheme, "<path>.tmp-<pid>.<ext>" (ffmpeg picks the container by the
  // extension): what a killed recording leaves is cleared by the next write to the same path.
  video.partial_path = path + ".tmp-" + std::to_string(::getpid()) + (extension.empty() ? ".mp4" : extension);
  // ffmpeg opens its output only once frames arrive, and popen succeeds whatever happens after: the
  // partial file is created here, so that a folder that cannot be written fails now, with its reason.
  if (std::FILE* probe = std::fopen(video.partial_path.c_str(), "wb"))
    std::fclose(probe);
  else
    throw CaptureError(path + ": cannot write the video beside it (" + video.partial_path +
                       "): " + std::strerror(errno));
  const std::string command = "ffmpeg -loglevel error -y -f rawvideo -pix_fmt rgb24 -s " + std::to_string(video.width) +
                              "x" + std::to_string(video.height) + " -r " + std::to_string(fps) +
                              " -i - -c:v libx264 -pix_fmt yuv420p -crf 18 '" + video.partial_path + "'";
  // A dying ffmpeg must be an error to report (EPIPE below), not a silent exit 141 by SIGPIPE.
  std::signal(SIGPIPE, SIG_IGN);
  video.ffmpeg = ::popen(command.c_str(), "w");
  if (!video.ffmpeg) {
    const int error = errno;
    std::remove(video.partial_path.c_str());
    throw CaptureError(path + ": cannot start ffmpeg: " + std::strerror(error));
  }
  return video;
}

namespace {

void write_video_frame(VideoRecorder& video, const Image& frame) {
  if (video.ffmpeg) {
    // SIGPIPE is ignored by the app: a dead ffmpeg (its output unwritable, the disk full) is EPIPE.
    const std::size_t row = static_cast<std::size_t>(video.width) * 3;
    for (int r = 0; r < video.height; ++r)
      if (std::fwrite(frame.rgb.data() + static_cast<std::size_t>(r) * frame.width * 3, 1, row, video.ffmpeg) != row) {
        const int error = errno;
        throw CaptureError(abandon_video(video) + ": ffmpeg stopped taking frames (" + std::strerror(error) +
                           "; a full disk, or an output it cannot write?); nothing written");
      }
  } else {
    char name[32];
    std::snprintf(name, sizeof name, "/frame_%05d.png", video.frames);
    try {
      write_whole_file(video.path + name, encode_png(frame));
    } catch (const std::exception& e) {
      abandon_video(video);
      throw CaptureError(e.what());
    }
  }
  ++video.frames;
}

}  // namespace

void add_video_frame(VideoRecorder& video, const Image& frame, double time_s) {
  if (frame.width < video.width || frame.height < video.height) return;
  if (video.captures++ == 0) video.first_time = time_s;
  // Video frame k shows the latest capture at or before k / fps: this capture fills every slot up
  // to its time (none when captures come faster than the rate, several after a stall).
  const double elapsed = std::max(time_s - video.first_time, 0.0);
  const int due = static_cast<int>(std::floor(elapsed * video.fps + 1e-6)) + 1;
  while (video.frames < due) write_video_frame(video, frame);
}

std::string finish_video(VideoRecorder& video) {
  std::string written = video.frames > 0 ? video.path : "";
  const VideoRecorder closing = video;
  video = {};
  if (closing.ffmpeg) {
    const bool ok = ::pclose(closing.ffmpeg) == 0;
    std::error_code error;
    if (ok && closing.frames > 0) {
      std::filesystem::rename(closing.partial_path, closing.path, error);
      if (error) throw CaptureError(closing.path + ": cannot rename the finished video: " + error.message());
    } else {
      std::filesystem::remove(closing.partial_path, error);
      if (!ok) throw CaptureError(closing.path + ": ffmpeg failed (a full disk?); nothing written");
      written.clear();
    }
  }
  return written;
}

}  // namespace engine
