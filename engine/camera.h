// camera.h — the viewer's camera: orbit a point, follow the character, or fly freely.
//
// One plain struct; yaw/pitch/distance describe the eye relative to the target in every mode
// (in Free mode the eye is `position` and yaw/pitch give the look direction).
#pragma once
#include "engine/spring.h"

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace engine {

enum class CameraMode { Follow, Orbit, Free };

struct Camera {
  CameraMode mode = CameraMode::Follow;
  glm::vec3 target{0.0f, 0.9f, 0.0f};    // what Orbit and Follow look at
  glm::vec3 target_velocity{0.0f};       // Follow's spring state
  glm::vec3 position{0.0f, 1.6f, 5.0f};  // Free mode's eye
  float yaw = 0.65f;                     // radians about +Y; 0 looks along -Z from +Z
  float pitch = 0.32f;                   // radians above the horizon
  float distance = 4.8f;                 // metres from the target
  float fov_y = glm::radians(42.0f);
  float follow_halflife = 0.25f;
};

inline glm::vec3 camera_offset(const Camera& c) {  // from target to eye
  return c.distance *
         glm::vec3(glm::cos(c.pitch) * glm::sin(c.yaw), glm::sin(c.pitch), glm::cos(c.pitch) * glm::cos(c.yaw));
}

inline glm::vec3 camera_eye(const Camera& c) {
  return c.mode == CameraMode::Free ? c.position : c.target + camera_offset(c);
}

inline glm::mat4 camera_view(const Camera& c) {
  const glm::vec3 eye = camera_eye(c);
  const glm::vec3 look = c.mode == CameraMode::Free ? eye - camera_offset(c) : c.target;
  return glm::lookAt(eye, look, glm::vec3(0.0f, 1.0f, 0.0f));
}

inline glm::mat4 camera_projection(const Camera& c, float aspect) {
  return glm::perspective(c.fov_y, aspect, 0.05f, 250.0f);
}

inline void camera_orbit(Camera& c, float delta_yaw, float delta_pitch) {
  c.yaw += delta_yaw;
  c.pitch = glm::clamp(c.pitch + delta_pitch, -0.2f, 1.45f);
}

inline void camera_zoom(Camera& c, float wheel_steps) {
  c.distance = glm::clamp(c.distance * glm::pow(0.88f, wheel_steps), 1.0f, 40.0f);
}

// Follow mode: the target chases the subject through a spring, so the view never jerks.
inline void camera_follow(Camera& c, const glm::vec3& subject, float dt) {
  if (c.mode != CameraMode::Follow) return;
  spring_damper_exact(c.target, c.target_velocity, subject, c.follow_halflife, dt);
}

// Free mode: move in the camera's own frame (x right, y up, z forward), metres per second.
inline void camera_fly(Camera& c, const glm::vec3& local_velocity, float dt) {
  if (c.mode != CameraMode::Free) return;
  const glm::vec3 forward = -glm::normalize(camera_offset(c));
  const glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0.0f, 1.0f, 0.0f)));
  c.position += (right * local_velocity.x + glm::vec3(0, 1, 0) * local_velocity.y + forward * local_velocity.z) * dt;
}

}  // namespace engine
