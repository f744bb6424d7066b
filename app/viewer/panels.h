// panels.h — the viewer's ImGui panels, one file each; they read and edit ViewerState only.
#pragma once
#include "app/viewer/viewer_state.h"
#include "engine/renderer.h"

#include <vector>

namespace app {

struct Layout {
  engine::Viewport sidebar, plots, scene;  // framebuffer pixels
};
Layout compute_layout(int width, int height, bool show_ui);

void draw_drive_panel(ViewerState& state);    // panel_drive.cpp: mode, run control, camera, drive tuning
void draw_markers_panel(ViewerState& state);  // panel_markers.cpp: knock-out list and presets
void draw_export_panel(ViewerState& state);   // panel_export.cpp: take, screenshot, video
void draw_author_panel(ViewerState& state);   // panel_author.cpp: path, takes, edits, session
void draw_plots_panel(ViewerState& state, const engine::Viewport& area);        // panel_plots.cpp
void draw_timeline(ViewerState& state, const engine::Viewport& scene);          // panel_timeline.cpp
void draw_hud(ViewerState& state, const std::vector<engine::Viewport>& views);  // panel_hud.cpp

// The left column that hosts the drive, markers and export panels.
void draw_sidebar(ViewerState& state, const engine::Viewport& area);

}  // namespace app
