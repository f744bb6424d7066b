// viewer_scene.h — turns the viewer's state into renderer geometry, one scene per viewport.
#pragma once
#include "app/viewer/viewer_state.h"
#include "engine/renderer.h"

namespace app {

constexpr float kJointRadius = 0.034f;  // also the picking radius

// Colours (sRGB) that mean the same everywhere: panels, plots and the 3D view.
extern const glm::vec4 kModelColors[2];  // left / right character
extern const glm::vec4 kMissingColor, kReconstructedColor, kContactColor, kGhostColor, kDesiredColor;

// The character of slot `slot` (interpolated by alpha), its ghost, trails and contact rings.
void build_slot_scene(const ViewerState& state, int slot, float alpha, engine::Scene& scene);

}  // namespace app
