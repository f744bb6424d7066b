// window.h — one GLFW window with an OpenGL 3.3 core context (glad) and Dear ImGui on top.
//
//   Window w = open_window({"flowstep", 1280, 720});
//   while (!window_should_close(w)) { begin_frame(w); ...ImGui and drawing...; end_frame(w); }
//   close_window(w);
// Failures (no display, no OpenGL 3.3) throw std::runtime_error with GLFW's reason.
#pragma once
#include <string>

struct GLFWwindow;

namespace engine {

struct WindowOptions {
  std::string title = "flowstep";
  int width = 1280, height = 720;
  int samples = -1;      // MSAA; 0 turns it off; -1: 4 on a GPU, 0 under software OpenGL (llvmpipe),
                         // where multisampling costs more than the rest of the frame
  bool vsync = true;     // off for benchmarks and scripted runs
  float ui_scale = 1.0f;
};

struct Window {
  GLFWwindow* handle = nullptr;
  int framebuffer_width = 0, framebuffer_height = 0;  // refreshed by begin_frame
  int samples = 0;                                    // the MSAA samples asked for
  bool software = false;                              // llvmpipe, softpipe or another CPU rasterizer
  std::string renderer;                               // GL_RENDERER
};

Window open_window(const WindowOptions& options);
void close_window(Window& window);
bool window_should_close(const Window& window);
void request_close(Window& window);

// Polls events, starts an ImGui frame, clears the framebuffer to the style's WindowBg colour (so a
// window docked to the edges may draw no background: SetNextWindowBgAlpha(0)).
void begin_frame(Window& window);
void end_frame(Window& window);    // render_ui then present
void render_ui(Window& window);    // draws ImGui over the frame (read pixels after this)
void present(Window& window);      // swaps buffers

void apply_dark_theme(float scale);  // the flowstep look: ImGui's dark style, rounded and calm

}  // namespace engine
