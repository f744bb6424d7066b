// test_viewer_ui_damage.cpp — the UI layer's damage tracking (engine/ui_layer.h), without OpenGL:
// real ImGui frames are built and compared; what differs, and only that, must be drawn again.
#include "engine/ui_layer.h"

#include <catch2/catch.hpp>

#include <string>
#include <vector>

namespace {

const engine::UiRect kPanel{0.0f, 0.0f, 300.0f, 600.0f};  // a panel docked to the left edge

// An ImGui context with a built font atlas: enough to lay out and draw windows, nothing to show them.
// New windows are hidden in their first frame (ImGui sizes them then): tests start after warm_up().
struct Frames {
  ImGuiContext* context = ImGui::CreateContext();
  Frames() {
    ImGuiIO& io = ImGui::GetIO();
    io.DisplaySize = ImVec2(800.0f, 600.0f);
    io.IniFilename = nullptr;
    ImGui::GetStyle().WindowBorderSize = 0.0f;  // as the viewer's docked panels (a border would reach past the area)
    unsigned char* pixels = nullptr;
    int width = 0, height = 0;
    io.Fonts->GetTexDataAsRGBA32(&pixels, &width, &height);
  }
  ~Frames() { ImGui::DestroyContext(context); }

  template <class Build>
  void warm_up(Build&& build) {
    frame(build);
    frame(build);
  }
  template <class Build>
  const ImDrawData& frame(Build&& build) {
    ImGui::GetIO().DeltaTime = 1.0f / 60.0f;
    ImGui::NewFrame();
    build();
    ImGui::Render();
    return *ImGui::GetDrawData();
  }
};

// The panel: three lines of text, the middle one given; `popup` adds a window across its edge.
void panel(const std::string& middle, bool popup = false) {
  ImGui::SetNextWindowPos(ImVec2(0.0f, 0.0f));
  ImGui::SetNextWindowSize(ImVec2(300.0f, 600.0f));
  ImGui::Begin("panel", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove);
  for (int i = 0; i < 10; ++i) ImGui::Text("a line that stays the same, number %d", i);
  ImGui::Text("%s", middle.c_str());
  for (int i = 0; i < 10; ++i) ImGui::Text("another line that stays, number %d", i);
  ImGui::End();
  ImGui::SetNextWindowPos(ImVec2(500.0f, 20.0f));  // an overlay elsewhere: always live
  ImGui::Begin("overlay", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize);
  ImGui::Text("12.3 ms");
  ImGui::End();
  if (popup) {
    ImGui::SetNextWindowPos(ImVec2(250.0f, 100.0f));
    ImGui::SetNextWindowSize(ImVec2(200.0f, 80.0f));
    ImGui::Begin("popup", nullptr, ImGuiWindowFlags_NoDecoration);
    ImGui::Text("over the panel's edge");
    ImGui::End();
  }
}

engine::UiRect union_of(const std::vector<engine::UiRect>& rects) {
  engine::UiRect u{1e30f, 1e30f, -1e30f, -1e30f};
  for (const engine::UiRect& r : rects) u = engine::unite(u, r);
  return u;
}

bool covers(const engine::UiRect& outer, const engine::UiRect& inner) {
  return outer.x <= inner.x && outer.y <= inner.y && outer.z >= inner.z && outer.w >= inner.w;
}

ImDrawVert vertex(float x, float y) {
  ImDrawVert v{};
  v.pos = ImVec2(x, y);
  v.col = 0xffffffff;
  return v;
}

}  // namespace

TEST_CASE("vertex damage is the bounds of the vertices between the common prefix and suffix", "[ui]") {
  std::vector<ImDrawVert> before, after;
  for (int i = 0; i < 10; ++i) before.push_back(vertex(10.0f * i, 5.0f));
  after = before;
  CHECK(engine::is_none(engine::vertex_damage(before.data(), 10, after.data(), 10)));

  after[4] = vertex(40.0f, 7.0f);  // one vertex moved: its old and new place
  engine::UiRect d = engine::vertex_damage(before.data(), 10, after.data(), 10);
  CHECK(d.x == 40.0f);
  CHECK(d.z == 40.0f);
  CHECK(d.y == 5.0f);
  CHECK(d.w == 7.0f);

  after = before;  // two vertices inserted in the middle: only they, not the ones shifted after them
  after.insert(after.begin() + 5, {vertex(200.0f, 50.0f), vertex(210.0f, 60.0f)});
  d = engine::vertex_damage(before.data(), 10, after.data(), 12);
  CHECK(d.x == 200.0f);
  CHECK(d.z == 210.0f);
  CHECK(d.w == 60.0f);

  after = before;  // the last three removed: where they were
  d = engine::vertex_damage(before.data(), 10, after.data(), 7);
  CHECK(d.x == 70.0f);
  CHECK(d.z == 90.0f);

  after = before;  // a colour change is damage too
  after[2].col = 0xff0000ff;
  CHECK(engine::vertex_damage(before.data(), 10, after.data(), 10).x == 20.0f);
}

TEST_CASE("the UI layer damages only what changed between frames", "[ui]") {
  Frames frames;
  frames.warm_up([] { panel("take: 9.9 s"); });
  engine::UiLayer layer = engine::create_ui_layer(true);

  engine::find_ui_damage(layer, frames.frame([] { panel("take: 9.9 s"); }), &kPanel, 1, false);
  REQUIRE(layer.damage.size() == 1);  // the first frame: the whole area
  CHECK(covers(layer.damage[0], kPanel));
  REQUIRE(layer.cached.size() == 1);  // the panel is cached, the overlay drawn directly
  REQUIRE(layer.live.size() == 1);
  CHECK(std::string(layer.live[0]->_OwnerName) == "overlay");

  engine::find_ui_damage(layer, frames.frame([] { panel("take: 9.9 s"); }), &kPanel, 1, false);
  CHECK(layer.damage.empty());  // the same frame again

  // A longer middle line: only its own row, not the lines after it (whose vertices shifted).
  engine::find_ui_damage(layer, frames.frame([] { panel("take: 10.0 s"); }), &kPanel, 1, false);
  REQUIRE(layer.damage.size() == 1);
  const engine::UiRect row = layer.damage[0];
  CHECK(row.w - row.y < 30.0f);
  CHECK(row.z - row.x < 150.0f);
  CHECK(covers(kPanel, row));
  const float line_height = ImGui::GetTextLineHeightWithSpacing();
  CHECK(row.y < 10.0f + 11.0f * line_height);  // the 11th line, below the window's padding
  CHECK(row.w > 10.0f + 10.0f * line_height);

  engine::find_ui_damage(layer, frames.frame([] { panel("take: 10.0 s"); }), &kPanel, 1, true);
  REQUIRE(layer.damage.size() == 1);  // redraw_all (a resize, an expose)
  CHECK(covers(layer.damage[0], kPanel));
}

TEST_CASE("what a popup covers of the panel is drawn again while it is open and after it closes", "[ui]") {
  Frames frames;
  frames.warm_up([] { panel("steady", true); });
  engine::UiLayer layer = engine::create_ui_layer(true);
  const engine::UiRect under{250.0f, 100.0f, 300.0f, 180.0f};  // the popup's part inside the panel
  engine::find_ui_damage(layer, frames.frame([] { panel("steady"); }), &kPanel, 1, false);
  engine::find_ui_damage(layer, frames.frame([] { panel("steady"); }), &kPanel, 1, false);
  REQUIRE(layer.damage.empty());

  engine::find_ui_damage(layer, frames.frame([] { panel("steady", true); }), &kPanel, 1, false);
  CHECK(layer.cached.size() == 1);  // the popup crosses the area's edge: live
  CHECK(layer.live.size() == 2);
  CHECK(covers(union_of(layer.damage), under));
  CHECK(covers(union_of(layer.live_bounds), {250.0f, 100.0f, 450.0f, 180.0f}));

  engine::find_ui_damage(layer, frames.frame([] { panel("steady"); }), &kPanel, 1, false);
  CHECK(covers(union_of(layer.damage), under));  // closed: the panel comes back under it
  engine::find_ui_damage(layer, frames.frame([] { panel("steady"); }), &kPanel, 1, false);
  CHECK(layer.damage.empty());
}

TEST_CASE("a disabled UI layer draws every list directly and damages nothing", "[ui]") {
  Frames frames;
  frames.warm_up([] { panel("x"); });
  engine::UiLayer layer = engine::create_ui_layer(false);
  engine::find_ui_damage(layer, frames.frame([] { panel("x"); }), &kPanel, 1, false);
  CHECK(layer.cached.empty());
  CHECK(layer.live.size() == 2);
  CHECK(layer.damage.empty());
}
