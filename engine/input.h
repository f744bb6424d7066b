// input.h — what the user asks the character to do, from the keyboard and any gamepad GLFW maps.
//
// Keyboard: W/S forward/back, A/D sideways, Q/E turn, Shift run. Gamepad: left stick moves, right
// stick turns, either trigger runs. A scripted source (app/viewer/script.h) replaces the live axes when set.
// Mouse orbit/zoom/click come from ImGui's IO so that clicks on panels never reach the 3D view.
#pragma once
#include <glm/glm.hpp>

#include <optional>

struct GLFWwindow;

namespace engine {

struct DriveAxes {
  float forward = 0.0f;   // -1 back .. +1 forward
  float sideways = 0.0f;  // -1 right .. +1 left (the body frame's +x is the character's left)
  float turn = 0.0f;      // -1 right .. +1 left (counter-clockwise seen from above)
  float run = 0.0f;       // 0 walk .. 1 run
};

DriveAxes read_keyboard_axes(GLFWwindow* window);                // zero while ImGui has the keyboard
DriveAxes read_gamepad_axes(float deadzone = 0.15f);             // the first connected gamepad, or zero
DriveAxes combine_axes(const DriveAxes& a, const DriveAxes& b);  // the larger magnitude per axis

// The scripted axes, when a script holds any, else the live ones.
inline DriveAxes resolve_axes(const DriveAxes& live, const std::optional<DriveAxes>& scripted) {
  return scripted ? *scripted : live;
}

struct MouseInput {
  glm::vec2 drag{0.0f};      // pixels moved with the left or right button held over the 3D view
  float wheel = 0.0f;        // scroll steps over the 3D view
  bool clicked = false;      // a left click (press and release without dragging) over the 3D view
  glm::vec2 position{0.0f};  // pixels from the framebuffer's top-left
};

MouseInput read_mouse();  // call between ImGui's NewFrame and the panels' windows

// Free camera motion from the arrow keys and PageUp/PageDown, metres per second in camera space.
glm::vec3 read_fly_keys(GLFWwindow* window, float speed);

}  // namespace engine
