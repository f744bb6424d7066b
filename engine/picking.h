// picking.h — which sphere is under the mouse: a ray from the camera through a pixel, tested
// against marker spheres. Header-only; nothing here touches OpenGL.
#pragma once
#include <glm/glm.hpp>

namespace engine {

struct Ray {
  glm::vec3 origin{0.0f};
  glm::vec3 direction{0.0f, 0.0f, -1.0f};  // unit length
};

// The ray through pixel (px, py) of a viewport (pixels from its top-left corner).
inline Ray screen_ray(const glm::mat4& view, const glm::mat4& projection, float px, float py, float viewport_width,
                      float viewport_height) {
  const glm::vec2 ndc(2.0f * px / viewport_width - 1.0f, 1.0f - 2.0f * py / viewport_height);
  const glm::mat4 inverse = glm::inverse(projection * view);
  glm::vec4 near_point = inverse * glm::vec4(ndc, -1.0f, 1.0f);
  glm::vec4 far_point = inverse * glm::vec4(ndc, 1.0f, 1.0f);
  near_point /= near_point.w;
  far_point /= far_point.w;
  return {glm::vec3(near_point), glm::normalize(glm::vec3(far_point - near_point))};
}

// Distance along the ray to the sphere's near surface, or a negative number on a miss.
inline float ray_sphere(const Ray& ray, const glm::vec3& centre, float radius) {
  const glm::vec3 oc = ray.origin - centre;
  const float b = glm::dot(oc, ray.direction);
  const float c = glm::dot(oc, oc) - radius * radius;
  const float discriminant = b * b - c;
  if (discriminant < 0.0f) return -1.0f;
  const float t = -b - glm::sqrt(discriminant);
  return t >= 0.0f ? t : -b + glm::sqrt(discriminant);
}

// Index of the nearest sphere the ray hits (all of the same radius), or -1.
inline int pick_sphere(const Ray& ray, const glm::vec3* centres, int count, float radius) {
  int best = -1;
  float best_t = 1e30f;
  for (int i = 0; i < count; ++i) {
    const float t = ray_sphere(ray, centres[i], radius);
    if (t >= 0.0f && t < best_t) best = i, best_t = t;
  }
  return best;
}

}  // namespace engine
