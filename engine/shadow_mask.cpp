// shadow_mask.cpp — the bones' soft shadows on the CPU (see shadow_mask.h).
#include "engine/shadow_mask.h"

#include <algorithm>
#include <cmath>

namespace engine {
namespace {

float blur_at(float height) { return 0.03f + 0.22f * height; }  // the penumbra grows with height

float reach(const ShadowCaster& c) { return c.radius + blur_at(std::max(c.start_height, c.end_height)); }

}  // namespace

ShadowCaster project_shadow(const glm::vec3& from, const glm::vec3& to, float radius,
                            const glm::vec3& light_direction) {
  const glm::vec2 slope = glm::vec2(light_direction.x, light_direction.z) / light_direction.y;
  return {glm::vec2(from.x, from.z) - slope * from.y, glm::vec2(to.x, to.z) - slope * to.y, radius, from.y, to.y};
}

glm::vec4 shadow_box(const std::vector<ShadowCaster>& casters) {
  glm::vec4 box(1e9f, 1e9f, -1e9f, -1e9f);
  for (const ShadowCaster& c : casters) {
    const float r = reach(c);
    box = glm::vec4(glm::min(glm::vec2(box.x, box.y), glm::min(c.start, c.end) - r),
                    glm::max(glm::vec2(box.z, box.w), glm::max(c.start, c.end) + r));
  }
  return casters.empty() ? glm::vec4(0.0f, 0.0f, -1.0f, -1.0f) : box;
}

void splat_shadows(const std::vector<ShadowCaster>& casters, const glm::vec4& box, int size, float* darkness) {
  std::fill(darkness, darkness + size_t(size) * size_t(size), 0.0f);
  if (box.z <= box.x || box.w <= box.y) return;
  const float ox = box.x, oz = box.y, tx = (box.z - box.x) / float(size), tz = (box.w - box.y) / float(size);
  for (const ShadowCaster& c : casters) {
    const float r = reach(c);
    const int i0 = std::max(0, int(std::floor((std::min(c.start.x, c.end.x) - r - ox) / tx)));
    const int i1 = std::min(size - 1, int(std::ceil((std::max(c.start.x, c.end.x) + r - ox) / tx)));
    const int j0 = std::max(0, int(std::floor((std::min(c.start.y, c.end.y) - r - oz) / tz)));
    const int j1 = std::min(size - 1, int(std::ceil((std::max(c.start.y, c.end.y) + r - oz) / tz)));
    const float sx = c.end.x - c.start.x, sz = c.end.y - c.start.y;
    const float inverse_length2 = 1.0f / std::max(sx * sx + sz * sz, 1e-8f);
    const float h0 = c.start_height, dh = c.end_height - c.start_height, radius = c.radius;
    for (int j = j0; j <= j1; ++j) {
      float* row = darkness + size_t(j) * size_t(size);
      const float dz = oz + (float(j) + 0.5f) * tz - c.start.y;
      for (int i = i0; i <= i1; ++i) {  // plain float arithmetic, so that the compiler vectorizes it
        const float dx = ox + (float(i) + 0.5f) * tx - c.start.x;
        const float t = std::min(std::max((dx * sx + dz * sz) * inverse_length2, 0.0f), 1.0f);
        const float height = h0 + dh * t;
        const float soft = blur_at(height);
        const float ex = dx - sx * t, ez = dz - sz * t;
        const float u =
            std::min(std::max((std::sqrt(ex * ex + ez * ez) - (radius - 0.5f * soft)) / (1.5f * soft), 0.0f), 1.0f);
        const float s = 1.0f - u * u * (3.0f - 2.0f * u);  // 1 - smoothstep
        const float strength = 0.8f - 0.45f * std::min(std::max(height * (1.0f / 1.6f), 0.0f), 1.0f);
        row[i] = std::max(row[i], s * strength);
      }
    }
  }
}

}  // namespace engine
