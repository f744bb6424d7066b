#include "engine/window.h"

#include "engine/copy_sub_buffer.h"

// glad before GLFW: glad refuses a GL header included ahead of it.
#include <glad/gl.h>

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <filesystem>
#include <stdexcept>
#include <thread>

namespace engine {
namespace {

std::string last_glfw_error;
bool exposed = false;  // one window per process: the refresh callback has nothing else to reach

void remember_expose(GLFWwindow*) { exposed = true; }

// Waits until a refresh interval has passed since the last present (a no-op without pacing).
void pace(Window& window) {
  if (window.paced_interval.count() == 0) return;
  std::this_thread::sleep_until(window.last_present + window.paced_interval);
  window.last_present = std::chrono::steady_clock::now();
}

void remember_glfw_error(int, const char* description) { last_glfw_error = description; }

void load_font(float scale) {
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // a tool that is tested by script must not depend on saved layouts
  const char* font = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
  if (std::filesystem::exists(font))
    io.Fonts->AddFontFromFileTTF(font, 15.0f * scale);
  else
    io.Fonts->AddFontDefault();
}

// A window with a current OpenGL 3.3 core context and its functions loaded.
GLFWwindow* create_gl_window(const WindowOptions& options, int samples) {
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, samples);
  // No stencil: with one, llvmpipe clears depth alone by masking every depth word, far slower.
  glfwWindowHint(GLFW_STENCIL_BITS, 0);
  GLFWwindow* handle = glfwCreateWindow(options.width, options.height, options.title.c_str(), nullptr, nullptr);
  if (!handle) {
    glfwTerminate();
    throw std::runtime_error("cannot open an OpenGL 3.3 window: " + last_glfw_error);
  }
  glfwMakeContextCurrent(handle);
  glfwSwapInterval(options.vsync ? 1 : 0);
  if (!gladLoadGL(glfwGetProcAddress)) {
    glfwDestroyWindow(handle);
    glfwTerminate();
    throw std::runtime_error("cannot load the OpenGL 3.3 functions");
  }
  return handle;
}

bool is_software_renderer(const std::string& renderer) {
  for (const char* name : {"llvmpipe", "softpipe", "SWR", "Software Rasterizer"})
    if (renderer.find(name) != std::string::npos) return true;
  return false;
}

}  // namespace

Window open_window(const WindowOptions& options) {
  glfwSetErrorCallback(remember_glfw_error);
  if (!glfwInit()) throw std::runtime_error("cannot start GLFW (no display?): " + last_glfw_error);
  Window window;
  window.samples = options.samples < 0 ? 4 : options.samples;
  window.handle = create_gl_window(options, window.samples);
  window.renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  window.software = is_software_renderer(window.renderer);
  if (options.samples < 0 && window.software) {  // the sample count is fixed when the window is made
    glfwDestroyWindow(window.handle);
    window.samples = 0;
    window.handle = create_gl_window(options, 0);
  }
  if (window.samples > 0) glEnable(GL_MULTISAMPLE);
  window.partial_present = window.software && window.samples == 0 && copy_sub_buffer_available();
  if (window.partial_present && options.vsync) {
    const GLFWvidmode* mode = glfwGetVideoMode(glfwGetPrimaryMonitor());
    const int hz = mode && mode->refreshRate > 0 ? mode->refreshRate : 60;
    window.paced_interval =
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / hz));
  }
  glfwSetWindowRefreshCallback(window.handle, remember_expose);

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  load_font(options.ui_scale);
  apply_dark_theme(options.ui_scale);
  ImGui_ImplGlfw_InitForOpenGL(window.handle, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  glfwGetFramebufferSize(window.handle, &window.framebuffer_width, &window.framebuffer_height);
  return window;
}

void close_window(Window& window) {
  if (!window.handle) return;
  if (ImGui::GetCurrentContext()) {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  glfwDestroyWindow(window.handle);
  glfwTerminate();
  window = {};
}

bool window_should_close(const Window& window) { return glfwWindowShouldClose(window.handle); }
void request_close(Window& window) { glfwSetWindowShouldClose(window.handle, GLFW_TRUE); }

void begin_frame(Window& window) {
  glfwPollEvents();
  const int width = window.framebuffer_width, height = window.framebuffer_height;
  glfwGetFramebufferSize(window.handle, &window.framebuffer_width, &window.framebuffer_height);
  if (exposed || width != window.framebuffer_width || height != window.framebuffer_height)
    window.needs_full_present = true;
  exposed = false;
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  glViewport(0, 0, window.framebuffer_width, window.framebuffer_height);
}

// Cleared to the panels' colour, so that panels docked to the window's edges can leave their
// background out: under a software rasterizer (llvmpipe) a translucent, textured full-height quad
// costs more than the whole 3D view.
void clear_window(const Window&) {
  const ImVec4 panel = ImGui::GetStyle().Colors[ImGuiCol_WindowBg];
  glClearColor(panel.x, panel.y, panel.z, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

void clear_region(const Window& window, const Viewport& region) {
  const ImVec4 panel = ImGui::GetStyle().Colors[ImGuiCol_WindowBg];
  glEnable(GL_SCISSOR_TEST);
  glScissor(region.x, window.framebuffer_height - region.y - region.height, region.width, region.height);
  glClearColor(panel.x, panel.y, panel.z, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  glDisable(GL_SCISSOR_TEST);
}

// With partial presentation even a whole frame is copied, not swapped: a swap leaves the back buffer
// undefined, a copy leaves it as it was, so the back buffer always holds the picture on screen (the
// next frame draws only what changed, and screenshots read it as it is).
void present(Window& window) {
  if (window.partial_present) {
    pace(window);
    copy_sub_buffer(0, 0, window.framebuffer_width, window.framebuffer_height);
  } else {
    glfwSwapBuffers(window.handle);
  }
  window.needs_full_present = false;
}

void present_regions(Window& window, const Viewport* regions, int count) {
  if (!window.partial_present || window.needs_full_present) return present(window);
  pace(window);
  for (int i = 0; i < count; ++i) {
    const Viewport& r = regions[i];
    copy_sub_buffer(r.x, window.framebuffer_height - r.y - r.height, r.width, r.height);
  }
}

void apply_dark_theme(float scale) {
  ImGui::StyleColorsDark();
  ImGuiStyle& s = ImGui::GetStyle();
  s.WindowRounding = 6.0f;
  s.ChildRounding = 4.0f;
  s.FrameRounding = 4.0f;
  s.GrabRounding = 4.0f;
  s.PopupRounding = 4.0f;
  s.ScrollbarRounding = 6.0f;
  s.TabRounding = 4.0f;
  s.WindowBorderSize = 0.0f;
  s.FrameBorderSize = 0.0f;
  s.WindowPadding = ImVec2(10, 10);
  s.FramePadding = ImVec2(8, 4);
  s.ItemSpacing = ImVec2(8, 6);
  s.ItemInnerSpacing = ImVec2(6, 4);
  s.IndentSpacing = 14.0f;
  s.ScrollbarSize = 12.0f;
  s.GrabMinSize = 10.0f;
  ImVec4* c = s.Colors;
  const ImVec4 accent(0.98f, 0.60f, 0.22f, 1.0f);  // flowstep orange
  c[ImGuiCol_Text] = ImVec4(0.90f, 0.91f, 0.93f, 1.0f);
  c[ImGuiCol_TextDisabled] = ImVec4(0.50f, 0.52f, 0.56f, 1.0f);
  c[ImGuiCol_WindowBg] = ImVec4(0.105f, 0.11f, 0.125f, 1.0f);
  c[ImGuiCol_ChildBg] = ImVec4(0.0f, 0.0f, 0.0f, 0.0f);  // not drawn: what children hold has its own
  c[ImGuiCol_PopupBg] = ImVec4(0.12f, 0.125f, 0.14f, 0.98f);
  c[ImGuiCol_Border] = ImVec4(0.22f, 0.23f, 0.26f, 0.6f);
  c[ImGuiCol_FrameBg] = ImVec4(0.17f, 0.18f, 0.20f, 1.0f);
  c[ImGuiCol_FrameBgHovered] = ImVec4(0.22f, 0.23f, 0.26f, 1.0f);
  c[ImGuiCol_FrameBgActive] = ImVec4(0.26f, 0.27f, 0.30f, 1.0f);
  c[ImGuiCol_TitleBg] = ImVec4(0.09f, 0.095f, 0.105f, 1.0f);
  c[ImGuiCol_TitleBgActive] = ImVec4(0.12f, 0.125f, 0.14f, 1.0f);
  c[ImGuiCol_Header] = ImVec4(0.20f, 0.21f, 0.24f, 1.0f);
  c[ImGuiCol_HeaderHovered] = ImVec4(0.26f, 0.27f, 0.31f, 1.0f);
  c[ImGuiCol_HeaderActive] = ImVec4(0.30f, 0.31f, 0.35f, 1.0f);
  c[ImGuiCol_Button] = ImVec4(0.20f, 0.21f, 0.24f, 1.0f);
  c[ImGuiCol_ButtonHovered] = ImVec4(0.28f, 0.29f, 0.33f, 1.0f);
  c[ImGuiCol_ButtonActive] = ImVec4(accent.x, accent.y, accent.z, 0.55f);
  c[ImGuiCol_CheckMark] = accent;
  c[ImGuiCol_SliderGrab] = ImVec4(accent.x, accent.y, accent.z, 0.8f);
  c[ImGuiCol_SliderGrabActive] = accent;
  c[ImGuiCol_Separator] = ImVec4(0.22f, 0.23f, 0.26f, 1.0f);
  c[ImGuiCol_Tab] = ImVec4(0.15f, 0.155f, 0.17f, 1.0f);
  c[ImGuiCol_TabHovered] = ImVec4(0.28f, 0.29f, 0.33f, 1.0f);
  c[ImGuiCol_TabActive] = ImVec4(0.23f, 0.24f, 0.27f, 1.0f);
  c[ImGuiCol_PlotLines] = accent;
  c[ImGuiCol_PlotHistogram] = accent;
  s.ScaleAllSizes(scale);
}

}  // namespace engine
