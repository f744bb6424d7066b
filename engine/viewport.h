// viewport.h — a rectangle of the window in pixels, origin at the top-left (as ImGui measures).
#pragma once

namespace engine {

struct Viewport {
  int x = 0, y = 0, width = 1, height = 1;
  float aspect() const { return static_cast<float>(width) / static_cast<float>(height > 0 ? height : 1); }
};

}  // namespace engine
