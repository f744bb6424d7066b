// test_viewer_shadow.cpp — the bones' soft shadows splatted on the CPU (engine/shadow_mask.h): where
// they fall, how dark and how soft, and that overlapping bones do not darken twice.
#include "engine/shadow_mask.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

namespace {

constexpr int kSize = 128;

struct Mask {
  glm::vec4 box;
  std::vector<float> darkness = std::vector<float>(size_t(kSize) * kSize);
  float at(glm::vec2 floor) const {  // nearest texel
    const int i = std::clamp(int((floor.x - box.x) / (box.z - box.x) * kSize), 0, kSize - 1);
    const int j = std::clamp(int((floor.y - box.y) / (box.w - box.y) * kSize), 0, kSize - 1);
    return darkness[size_t(j) * kSize + size_t(i)];
  }
  float peak() const { return *std::max_element(darkness.begin(), darkness.end()); }
  int covered(float threshold) const {
    return int(std::count_if(darkness.begin(), darkness.end(), [&](float d) { return d > threshold; }));
  }
};

Mask splat(const std::vector<engine::ShadowCaster>& casters, const glm::vec4* box = nullptr) {
  Mask m;
  m.box = box ? *box : engine::shadow_box(casters);
  engine::splat_shadows(casters, m.box, kSize, m.darkness.data());
  return m;
}

engine::ShadowCaster floor_bone(float height) { return {{0.0f, 0.0f}, {0.4f, 0.0f}, 0.03f, height, height}; }

}  // namespace

TEST_CASE("a bone's shadow lies under it along the light, darkest on its spine", "[shadow]") {
  const glm::vec3 light(0.45f, 1.0f, 0.3f);
  const engine::ShadowCaster c = engine::project_shadow({0, 0.5f, 0}, {0, 1.0f, 0}, 0.05f, light);
  CHECK(c.start.x == Approx(-0.225f));  // half a metre up, moved back along the light's slope
  CHECK(c.start.y == Approx(-0.15f));
  CHECK(c.end.x == Approx(-0.45f));
  CHECK(c.start_height == 0.5f);
  CHECK(c.end_height == 1.0f);

  const Mask low = splat({floor_bone(0.0f)});
  CHECK(low.box.x < -0.03f);
  CHECK(low.box.z > 0.43f);
  CHECK(low.at({0.2f, 0.0f}) == Approx(0.8f).margin(0.02));  // on the spine: the darkest a bone casts
  CHECK(low.at({0.2f, 0.05f}) < 0.2f);                       // a few radii off: light
  CHECK(low.at({0.2f, 0.05f}) < low.at({0.2f, 0.02f}));
  for (float v : low.darkness) CHECK((v >= 0.0f && v <= 0.8f + 1e-6f));
}

TEST_CASE("a higher bone casts a fainter, softer shadow", "[shadow]") {
  const glm::vec4 box(-0.6f, -0.6f, 1.0f, 0.6f);  // one box for both, so texel counts compare
  const Mask low = splat({floor_bone(0.1f)}, &box), high = splat({floor_bone(1.2f)}, &box);
  CHECK(high.peak() < low.peak() - 0.1f);
  CHECK(high.covered(0.05f) > 2 * low.covered(0.05f));
  CHECK(high.covered(0.05f) > 0);
}

TEST_CASE("overlapping bones keep the darker shadow, not the sum; no casters, no shadow", "[shadow]") {
  const Mask one = splat({floor_bone(0.3f)});
  const Mask two = splat({floor_bone(0.3f), floor_bone(0.3f)});
  CHECK(two.darkness == one.darkness);

  const std::vector<engine::ShadowCaster> none;
  const glm::vec4 empty = engine::shadow_box(none);
  CHECK(empty.z < empty.x);
  Mask blank;
  blank.darkness.assign(blank.darkness.size(), 0.5f);  // stale values are cleared
  engine::splat_shadows(none, empty, kSize, blank.darkness.data());
  CHECK(blank.peak() == 0.0f);
}
