// window.h — one GLFW window with an OpenGL 3.3 core context (glad) and Dear ImGui on top.
//
//   Window w = open_window({"flowstep", 1280, 720});
//   while (!window_should_close(w)) {
//     begin_frame(w); clear_window(w); ...ImGui windows, drawing...;
//     ImGui::Render(); ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData()); present(w);
//   }
//   close_window(w);
// Failures (no display, no OpenGL 3.3) throw std::runtime_error with GLFW's reason.
//
// Partial presentation: under a software rasterizer, where every pixel costs, a frame may draw only
// what changed and show just those rectangles (present_regions); the window keeps the rest. It needs
// GLX_MESA_copy_sub_buffer; then frames are copied to the window, never swapped, so the back buffer
// keeps the whole picture from frame to frame. Elsewhere present_regions swaps the whole frame.
#pragma once
#include "engine/viewport.h"

#include <chrono>
#include <string>

struct GLFWwindow;

namespace engine {

struct WindowOptions {
  std::string title = "flowstep";
  int width = 1280, height = 720;
  int samples = -1;   // MSAA; 0 turns it off; -1: 4 on a GPU, 0 under software OpenGL (llvmpipe),
                      // where multisampling costs more than the rest of the frame
  bool vsync = true;  // off for benchmarks and scripted runs
  float ui_scale = 1.0f;
};

struct Window {
  GLFWwindow* handle = nullptr;
  int framebuffer_width = 0, framebuffer_height = 0;  // refreshed by begin_frame
  int samples = 0;                                    // the MSAA samples asked for
  bool software = false;                              // llvmpipe, softpipe or another CPU rasterizer
  std::string renderer;                               // GL_RENDERER
  bool partial_present = false;                       // present_regions shows only its rectangles
  bool needs_full_present = true;                     // first frame, resized or exposed: draw and show all
  // Copies to the window are not synchronized with the display: with vsync asked for, present
  // waits out the display's refresh interval itself.
  std::chrono::steady_clock::duration paced_interval{0};
  std::chrono::steady_clock::time_point last_present;
};

Window open_window(const WindowOptions& options);
void close_window(Window& window);
bool window_should_close(const Window& window);
void request_close(Window& window);

// Polls events (a resize or an expose sets needs_full_present) and starts an ImGui frame.
void begin_frame(Window& window);
// Clears to the style's WindowBg colour (so a window docked to the edges may draw no background:
// SetNextWindowBgAlpha(0)): the whole window (and its depth), or one region's colour.
void clear_window(const Window& window);
void clear_region(const Window& window, const Viewport& region);
void present(Window& window);  // shows the whole frame; the next frame may present regions again
// Shows only these regions of the back buffer when the window can (partial_present and not
// needs_full_present); otherwise swaps the whole frame.
void present_regions(Window& window, const Viewport* regions, int count);

void apply_dark_theme(float scale);  // the flowstep look: ImGui's dark style, rounded and calm

}  // namespace engine
