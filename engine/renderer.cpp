#include "engine/renderer.h"

#include <glm/gtc/constants.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>

namespace engine {
namespace {

constexpr int kShadowMaskSize = 128;  // texels across the shadow box (1-2 m): the softest penumbra, 4.5 cm, spans 3+

// The cube [-1, 1]^3 that capsule.vert stretches around each capsule; faces wound counter-clockwise
// seen from outside.
Mesh make_capsule_box_mesh() {
  std::vector<glm::vec3> corners;
  for (int i = 0; i < 8; ++i) corners.emplace_back(i & 1 ? 1.0f : -1.0f, i & 2 ? 1.0f : -1.0f, i & 4 ? 1.0f : -1.0f);
  const std::vector<unsigned> indices = {
      0, 4, 6, 0, 6, 2,  // -x
      1, 3, 7, 1, 7, 5,  // +x
      0, 1, 5, 0, 5, 4,  // -y
      2, 6, 7, 2, 7, 3,  // +y
      0, 2, 3, 0, 3, 1,  // -z
      4, 5, 7, 4, 7, 6,  // +z
  };
  return make_mesh(corners.data(), corners.size() * sizeof(glm::vec3), sizeof(glm::vec3), {{0, 3, 0}}, indices,
                   sizeof(Capsule),
                   {{1, 4, offsetof(Capsule, from)}, {2, 4, offsetof(Capsule, to)}, {3, 4, offsetof(Capsule, color)}});
}

void set_matrix(GLuint program, const char* name, const glm::mat4& m) {
  glUniformMatrix4fv(uniform(program, name), 1, GL_FALSE, glm::value_ptr(m));
}
void set_vec3(GLuint program, const char* name, const glm::vec3& v) {
  glUniform3fv(uniform(program, name), 1, glm::value_ptr(v));
}

// Window depth of the floor (y = 0) as a x_ndc + b y_ndc + c: a plane's 1 / z_view is affine across the
// screen, and a perspective depth is affine in 1 / z_view (glm::perspective: no skew, z_ndc = -P22 - P32 / z_view).
glm::vec3 floor_depth_coefficients(const View& view) {
  const glm::vec4 plane = glm::transpose(glm::inverse(view.view)) * glm::vec4(0.0f, 1.0f, 0.0f, 0.0f);  // in view space
  const glm::mat4& p = view.projection;
  // On the plane, n . (x_ndc z / -P00, y_ndc z / -P11, z) + d = 0  =>  1 / z = (n.x x / P00 + n.y y / P11 - n.z) / d.
  const glm::vec3 inverse_z(plane.x / (p[0][0] * plane.w), plane.y / (p[1][1] * plane.w), -plane.z / plane.w);
  const glm::vec3 depth = -0.5f * p[3][2] * inverse_z;
  return {depth.x, depth.y, depth.z + 0.5f * (1.0f - p[2][2])};
}

void draw_backdrop(const Renderer& r, const View& view) {
  const GLuint p = r.backdrop_program;
  glUseProgram(p);
  const glm::mat4 view_projection = view.projection * view.view;
  set_matrix(p, "u_inverse_view_projection", glm::inverse(view_projection));
  set_vec3(p, "u_floor_depth", floor_depth_coefficients(view));
  set_vec3(p, "u_eye", view.eye);
  set_vec3(p, "u_centre", glm::vec3(view.focus.x, 0.0f, view.focus.z));
  glUniform1f(uniform(p, "u_half_size"), 60.0f);
  set_vec3(p, "u_horizon_srgb", glm::pow(r.horizon, glm::vec3(1.0f / 2.2f)));
  set_vec3(p, "u_zenith_srgb", glm::pow(r.zenith, glm::vec3(1.0f / 2.2f)));
  glDepthFunc(GL_ALWAYS);  // it writes every pixel's depth: the view's depth clear
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDepthFunc(GL_LEQUAL);
}

void draw_shadow(const Renderer& r, const View& view, const glm::vec4& shadow_box, int tile) {
  const GLuint p = r.shadow_program;
  glUseProgram(p);
  set_matrix(p, "u_view_projection", view.projection * view.view);
  set_vec3(p, "u_eye", view.eye);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, r.shadow_texture);
  glUniform1i(uniform(p, "u_shadow_mask"), 0);
  glUniform4fv(uniform(p, "u_shadow_box"), 1, glm::value_ptr(shadow_box));
  glUniform2f(uniform(p, "u_shadow_tile"), float(tile) / kMaxViews, 1.0f / kMaxViews);
  glDisable(GL_DEPTH_TEST);  // on the floor, under everything that follows
  glDepthMask(GL_FALSE);
  glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  glDepthMask(GL_TRUE);
  glEnable(GL_DEPTH_TEST);
}

void draw_ribbons(const Renderer& r, const Scene& scene, const View& view) {
  if (scene.ribbons.empty()) return;
  glUseProgram(r.ribbon_program);
  set_matrix(r.ribbon_program, "u_view_projection", view.projection * view.view);
  glBindVertexArray(r.ribbon_mesh.vertex_array);
  upload_stream(GL_ARRAY_BUFFER, r.ribbon_mesh.vertex_buffer, scene.ribbons.data(),
                scene.ribbons.size() * sizeof(RibbonVertex));
  glDepthMask(GL_FALSE);
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(scene.ribbons.size()));
  glDepthMask(GL_TRUE);
}

void draw_capsules(Renderer& r, const Scene& scene, const View& view) {
  if (scene.capsules.empty()) return;
  r.scratch = scene.capsules;
  const auto translucent_begin =
      std::stable_partition(r.scratch.begin(), r.scratch.end(), [](const Capsule& c) { return c.style == kSolid; });
  const GLsizei opaque = static_cast<GLsizei>(translucent_begin - r.scratch.begin());
  const GLsizei total = static_cast<GLsizei>(r.scratch.size());

  const GLuint p = r.capsule_program;
  glUseProgram(p);
  set_matrix(p, "u_view_projection", view.projection * view.view);
  set_vec3(p, "u_eye", view.eye);
  set_vec3(p, "u_light_direction", glm::normalize(r.light_direction));
  glUniform1i(uniform(p, "u_coverage"), r.multisampled);
  glUniform1f(uniform(p, "u_pixel_size"), 2.0f / (view.projection[1][1] * float(view.viewport.height)));
  glCullFace(GL_FRONT);  // the box's back faces (capsule.vert)
  glBindVertexArray(r.capsule_mesh.vertex_array);
  // Two uploads rather than a base-instance draw, which OpenGL 3.3 lacks; orphaning keeps it cheap.
  upload_stream(GL_ARRAY_BUFFER, r.capsule_mesh.instance_buffer, r.scratch.data(), opaque * sizeof(Capsule));
  if (opaque > 0) {  // multisampled, the silhouettes' coverage goes to the samples, not to blending
    if (r.multisampled) glDisable(GL_BLEND), glEnable(GL_SAMPLE_ALPHA_TO_COVERAGE);
    glDrawElementsInstanced(GL_TRIANGLES, r.capsule_mesh.index_count, GL_UNSIGNED_INT, nullptr, opaque);
    if (r.multisampled) glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE), glEnable(GL_BLEND);
  }
  if (total > opaque) {
    upload_stream(GL_ARRAY_BUFFER, r.capsule_mesh.instance_buffer, r.scratch.data() + opaque,
                  (total - opaque) * sizeof(Capsule));
    glDepthMask(GL_FALSE);
    glDrawElementsInstanced(GL_TRIANGLES, r.capsule_mesh.index_count, GL_UNSIGNED_INT, nullptr, total - opaque);
    glDepthMask(GL_TRUE);
  }
  glCullFace(GL_BACK);
}

}  // namespace

void add_ground_path(Scene& scene, const glm::vec3* points, int count, const glm::vec4& color, float width,
                     float fade_start) {
  constexpr float kLift = 0.004f;  // above the floor, below any foot
  for (int i = 0; i + 1 < count; ++i) {
    const glm::vec2 a(points[i].x, points[i].z), b(points[i + 1].x, points[i + 1].z);
    const glm::vec2 d = b - a;
    if (glm::dot(d, d) < 1e-10f) continue;
    const glm::vec2 side = 0.5f * width * glm::normalize(glm::vec2(-d.y, d.x));
    auto alpha_at = [&](int k) {
      const float u = static_cast<float>(k) / static_cast<float>(count - 1);
      return u <= fade_start ? color.a : color.a * (1.0f - (u - fade_start) / (1.0f - fade_start + 1e-6f));
    };
    const glm::vec4 ca(glm::vec3(color), alpha_at(i)), cb(glm::vec3(color), alpha_at(i + 1));
    const glm::vec3 a0(a.x + side.x, kLift, a.y + side.y), a1(a.x - side.x, kLift, a.y - side.y);
    const glm::vec3 b0(b.x + side.x, kLift, b.y + side.y), b1(b.x - side.x, kLift, b.y - side.y);
    scene.ribbons.insert(scene.ribbons.end(), {{a0, ca}, {a1, ca}, {b0, cb}, {b0, cb}, {a1, ca}, {b1, cb}});
  }
}

void add_ground_ring(Scene& scene, const glm::vec3& centre, float radius, float width, const glm::vec4& color) {
  constexpr int kSegments = 28;
  glm::vec3 ring[kSegments + 1];
  for (int i = 0; i <= kSegments; ++i) {
    const float angle = glm::two_pi<float>() * static_cast<float>(i) / kSegments;
    ring[i] = centre + radius * glm::vec3(std::cos(angle), 0.0f, std::sin(angle));
  }
  add_ground_path(scene, ring, kSegments + 1, color, width);
}

std::vector<Viewport> split_viewports(const Viewport& area, int count, int gap) {
  std::vector<Viewport> out;
  const int width = (area.width - gap * (count - 1)) / std::max(count, 1);
  for (int i = 0; i < count; ++i) out.push_back({area.x + i * (width + gap), area.y, width, area.height});
  return out;
}

std::vector<Viewport> uncovered_strips(const Viewport& area, const std::vector<Viewport>& views) {
  std::vector<Viewport> out;
  int x = area.x;
  for (const Viewport& v : views) {
    if (v.x > x) out.push_back({x, area.y, v.x - x, area.height});
    x = std::max(x, v.x + v.width);
  }
  if (area.x + area.width > x) out.push_back({x, area.y, area.x + area.width - x, area.height});
  return out;
}

Renderer create_renderer() {
  Renderer r;
  r.capsule_program = load_program("capsule");
  GLint samples = 0;
  glGetIntegerv(GL_SAMPLES, &samples);  // of the window's framebuffer
  r.multisampled = samples > 0;
  r.backdrop_program = load_program("backdrop");
  r.shadow_program = load_program("shadow");
  r.ribbon_program = load_program("ribbon");
  glGenTextures(1, &r.shadow_texture);
  glBindTexture(GL_TEXTURE_2D, r.shadow_texture);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, kShadowMaskSize * kMaxViews, kShadowMaskSize, 0, GL_RED, GL_UNSIGNED_BYTE,
               nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  r.shadow_texels.assign(size_t(kShadowMaskSize) * kShadowMaskSize * kMaxViews, 0);
  r.shadow_darkness.assign(size_t(kShadowMaskSize) * kShadowMaskSize, 0.0f);
  r.capsule_mesh = make_capsule_box_mesh();
  r.ribbon_mesh = make_mesh(nullptr, 0, sizeof(RibbonVertex),
                            {{0, 3, offsetof(RibbonVertex, position)}, {1, 4, offsetof(RibbonVertex, color)}}, {});
  glGenVertexArrays(1, &r.empty_vertex_array);
  return r;
}

void destroy_renderer(Renderer& r) {
  for (GLuint p : {r.capsule_program, r.backdrop_program, r.shadow_program, r.ribbon_program}) glDeleteProgram(p);
  destroy_mesh(r.capsule_mesh);
  destroy_mesh(r.ribbon_mesh);
  glDeleteTextures(1, &r.shadow_texture);
  glDeleteVertexArrays(1, &r.empty_vertex_array);
  r = {};
}

namespace {

void draw_view(Renderer& renderer, const Scene& scene, const View& view, const glm::vec4& shadow_box, int tile,
               int framebuffer_height) {
  const Viewport& v = view.viewport;
  const int gl_y = framebuffer_height - v.y - v.height;
  glViewport(v.x, gl_y, v.width, v.height);
  glEnable(GL_SCISSOR_TEST);
  glScissor(v.x, gl_y, v.width, v.height);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  glDisable(GL_BLEND);

  glBindVertexArray(renderer.empty_vertex_array);
  glDisable(GL_CULL_FACE);
  draw_backdrop(renderer, view);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  if (!scene.capsules.empty()) draw_shadow(renderer, view, shadow_box, tile);
  draw_ribbons(renderer, scene, view);
  glEnable(GL_CULL_FACE);
  draw_capsules(renderer, scene, view);

  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_SCISSOR_TEST);
  glBindVertexArray(0);
}

}  // namespace

void draw_scenes(Renderer& renderer, const Scene* scenes, const View* views, int count, int framebuffer_height) {
  count = std::min(count, kMaxViews);
  glm::vec4 boxes[kMaxViews];
  const int stride = kShadowMaskSize * kMaxViews;
  for (int i = 0; i < count; ++i) {
    renderer.casters.clear();
    for (const Capsule& c : scenes[i].capsules)
      if (c.style == kSolid && c.from != c.to)
        renderer.casters.push_back(project_shadow(c.from, c.to, c.radius, renderer.light_direction));
    boxes[i] = shadow_box(renderer.casters);
    splat_shadows(renderer.casters, boxes[i], kShadowMaskSize, renderer.shadow_darkness.data());
    for (int j = 0; j < kShadowMaskSize; ++j)
      for (int k = 0; k < kShadowMaskSize; ++k)
        renderer.shadow_texels[size_t(j) * stride + size_t(i) * kShadowMaskSize + k] =
            uint8_t(255.0f * renderer.shadow_darkness[size_t(j) * kShadowMaskSize + k] + 0.5f);
  }
  glBindTexture(GL_TEXTURE_2D, renderer.shadow_texture);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, stride);
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, kShadowMaskSize * count, kShadowMaskSize, GL_RED, GL_UNSIGNED_BYTE,
                  renderer.shadow_texels.data());
  glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  for (int i = 0; i < count; ++i) draw_view(renderer, scenes[i], views[i], boxes[i], i, framebuffer_height);
}

}  // namespace engine
