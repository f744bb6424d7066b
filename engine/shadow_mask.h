// shadow_mask.h — the bones' soft shadows on the floor, splatted on the CPU into a small darkness
// mask that darkens the floor under the characters (shaders/shadow.frag).
//
// Why the CPU: ~20 bones into 256² texels is a few tens of thousands of cheap evaluations (well
// under a millisecond), and an upload. Drawing the mask on the GPU instead made the floor wait for
// that off-screen pass to finish before it could sample it: under llvmpipe the main thread stalled
// on it in every view, every frame.
#pragma once
#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace engine {

// One bone's shadow: its spine projected along the light onto the floor (y = 0), and its heights.
struct ShadowCaster {
  glm::vec2 start{0.0f}, end{0.0f};  // floor x, z
  float radius = 0.03f;
  float start_height = 0.0f, end_height = 0.0f;
};

// The caster of the bone from -> to (world space) under a light from `light_direction`.
ShadowCaster project_shadow(const glm::vec3& from, const glm::vec3& to, float radius, const glm::vec3& light_direction);

// The floor box (min x, min z, max x, max z) the casters' shadows reach; empty (max < min) for none.
glm::vec4 shadow_box(const std::vector<ShadowCaster>& casters);

// The darkness (0 .. 1) of the casters over `box` in a size x size tile, row-major: texel (i, j) is the
// floor point box.xy + ((i, j) + 0.5) / size * (box.zw - box.xy). Overlapping bones keep the darker
// value, so joints do not darken twice; a higher bone casts a fainter, softer shadow.
void splat_shadows(const std::vector<ShadowCaster>& casters, const glm::vec4& box, int size, float* darkness);

}  // namespace engine
