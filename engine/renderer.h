// renderer.h — draws a Scene (capsules, ground ribbons) into a viewport: the checkered floor and
// the sky in one pass (which also writes the view's depth), the bones' soft shadows on the floor,
// ribbons, and instanced capsules ray cast in their boxes. Four passes, five draw calls per view;
// the shadows are splatted on the CPU into a small mask texture (engine/shadow_mask.h).
//
// Contents: scene records · building helpers (bones, rings, paths) · viewports · the renderer
#pragma once
#include "engine/gl.h"
#include "engine/shadow_mask.h"
#include "engine/viewport.h"

#include <glm/glm.hpp>
#include <vector>

namespace engine {

// ---------------------------------------------------------------- scene records
enum CapsuleStyle : int { kSolid = 0, kHollow = 1, kGhost = 2 };

// A bone (from != to) or a sphere (from == to). Colours are sRGB; alpha matters for ghosts.
struct Capsule {
  glm::vec3 from{0.0f};
  float radius = 0.03f;
  glm::vec3 to{0.0f};
  float style = kSolid;
  glm::vec4 color{1.0f};
};

struct RibbonVertex {
  glm::vec3 position;
  glm::vec4 color;  // sRGB, alpha blended
};

struct Scene {
  std::vector<Capsule> capsules;
  std::vector<RibbonVertex> ribbons;  // triangles on the floor
  void clear() { capsules.clear(), ribbons.clear(); }
};

// ---------------------------------------------------------------- building helpers
// A path on the floor (y is ignored) as a ribbon `width` wide; alpha fades from `fade_start`
// (0..1 along the path) to the end, so a trail can dissolve into the past.
void add_ground_path(Scene& scene, const glm::vec3* points, int count, const glm::vec4& color, float width,
                     float fade_start = 1.0f);
void add_ground_ring(Scene& scene, const glm::vec3& centre, float radius, float width, const glm::vec4& color);

// ---------------------------------------------------------------- viewports
// `count` side-by-side viewports filling `area`, separated by `gap` pixels.
std::vector<Viewport> split_viewports(const Viewport& area, int count, int gap = 2);
// The strips of `area` that none of its side-by-side `views` covers (the gaps, a rounding remainder).
std::vector<Viewport> uncovered_strips(const Viewport& area, const std::vector<Viewport>& views);

struct View {
  glm::mat4 view{1.0f}, projection{1.0f};
  glm::vec3 eye{0.0f};
  glm::vec3 focus{0.0f};  // the floor is drawn around it
  Viewport viewport;
};

// ---------------------------------------------------------------- the renderer
struct Renderer {
  GLuint capsule_program = 0, backdrop_program = 0, shadow_program = 0, ribbon_program = 0;
  Mesh capsule_mesh, ribbon_mesh;
  // The soft-shadow masks under the characters: one atlas, a kShadowMaskSize² tile per view, filled
  // on the CPU (shadow_texels, row-major) and uploaded once per frame before any view samples it;
  // re-filling one texture between views would make a software rasterizer finish the first view's
  // draws before the upload (the same kind of wait that the GPU-drawn mask caused).
  GLuint shadow_texture = 0;
  std::vector<uint8_t> shadow_texels;
  std::vector<float> shadow_darkness;  // one view's tile as splat_shadows makes it
  std::vector<ShadowCaster> casters;
  GLuint empty_vertex_array = 0;  // for the passes that make their vertices from gl_VertexID
  bool multisampled = false;      // capsules then anti-alias their ray-cast silhouettes (alpha to coverage)
  std::vector<Capsule> scratch;   // opaque first, then translucent
  glm::vec3 light_direction{0.45f, 1.0f, 0.3f};
  glm::vec3 horizon{0.030f, 0.034f, 0.042f}, zenith{0.006f, 0.008f, 0.013f};  // linear
};

Renderer create_renderer();  // needs a current OpenGL 3.3 context
void destroy_renderer(Renderer& renderer);
constexpr int kMaxViews = 4;  // views drawn in one frame (compare mode uses two)
// Draws `count` (<= kMaxViews) scenes, each into its view, after uploading every view's shadow mask.
void draw_scenes(Renderer& renderer, const Scene* scenes, const View* views, int count, int framebuffer_height);

}  // namespace engine
