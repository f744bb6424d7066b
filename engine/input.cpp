#include "engine/input.h"

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <cmath>

namespace engine {
namespace {

float key_axis(GLFWwindow* w, int positive, int negative) {
  return (glfwGetKey(w, positive) == GLFW_PRESS ? 1.0f : 0.0f) - (glfwGetKey(w, negative) == GLFW_PRESS ? 1.0f : 0.0f);
}

float dead(float v, float deadzone) {  // rescaled so the output still reaches +-1
  const float m = std::fabs(v);
  return m < deadzone ? 0.0f : std::copysign((m - deadzone) / (1.0f - deadzone), v);
}

float larger(float a, float b) { return std::fabs(a) >= std::fabs(b) ? a : b; }

}  // namespace

DriveAxes read_keyboard_axes(GLFWwindow* window) {
  if (ImGui::GetIO().WantCaptureKeyboard) return {};
  DriveAxes a;
  a.forward = key_axis(window, GLFW_KEY_W, GLFW_KEY_S);
  a.sideways = key_axis(window, GLFW_KEY_A, GLFW_KEY_D);
  a.turn = key_axis(window, GLFW_KEY_Q, GLFW_KEY_E);
  a.run =
      (glfwGetKey(window, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS || glfwGetKey(window, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS)
          ? 1.0f
          : 0.0f;
  return a;
}

DriveAxes read_gamepad_axes(float deadzone) {
  for (int jid = GLFW_JOYSTICK_1; jid <= GLFW_JOYSTICK_LAST; ++jid) {
    GLFWgamepadstate state;
    if (!glfwJoystickIsGamepad(jid) || !glfwGetGamepadState(jid, &state)) continue;
    DriveAxes a;
    a.forward = -dead(state.axes[GLFW_GAMEPAD_AXIS_LEFT_Y], deadzone);  // stick up is negative
    a.sideways = -dead(state.axes[GLFW_GAMEPAD_AXIS_LEFT_X], deadzone);
    a.turn = -dead(state.axes[GLFW_GAMEPAD_AXIS_RIGHT_X], deadzone);
    const float trigger =
        std::fmax(state.axes[GLFW_GAMEPAD_AXIS_RIGHT_TRIGGER], state.axes[GLFW_GAMEPAD_AXIS_LEFT_TRIGGER]);
    a.run = 0.5f * (trigger + 1.0f);  // triggers rest at -1
    return a;
  }
  return {};
}

DriveAxes combine_axes(const DriveAxes& a, const DriveAxes& b) {
  return {larger(a.forward, b.forward), larger(a.sideways, b.sideways), larger(a.turn, b.turn),
          std::fmax(a.run, b.run)};
}

MouseInput read_mouse() {
  const ImGuiIO& io = ImGui::GetIO();
  MouseInput m;
  m.position = {io.MousePos.x * io.DisplayFramebufferScale.x, io.MousePos.y * io.DisplayFramebufferScale.y};
  if (io.WantCaptureMouse) return m;
  if (ImGui::IsMouseDown(ImGuiMouseButton_Left) || ImGui::IsMouseDown(ImGuiMouseButton_Right))
    m.drag = {io.MouseDelta.x, io.MouseDelta.y};
  m.wheel = io.MouseWheel;
  m.clicked = ImGui::IsMouseReleased(ImGuiMouseButton_Left) && io.MouseDragMaxDistanceSqr[0] < 9.0f;
  return m;
}

glm::vec3 read_fly_keys(GLFWwindow* window, float speed) {
  if (ImGui::GetIO().WantCaptureKeyboard) return glm::vec3(0.0f);
  return speed * glm::vec3(key_axis(window, GLFW_KEY_RIGHT, GLFW_KEY_LEFT),
                           key_axis(window, GLFW_KEY_PAGE_UP, GLFW_KEY_PAGE_DOWN),
                           key_axis(window, GLFW_KEY_UP, GLFW_KEY_DOWN));
}

}  // namespace engine
