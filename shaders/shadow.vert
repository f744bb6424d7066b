#version 330 core
// The rectangle of the floor under the characters that their shadow mask covers (gl_VertexID 0..3,
// a triangle strip), just what the mask's texels span.
uniform mat4 u_view_projection;
uniform vec4 u_shadow_box;  // min x, min z, max x, max z
out vec3 v_world;
out vec2 v_uv;
void main() {
  v_uv = vec2((gl_VertexID & 1) == 0 ? 0.0 : 1.0, (gl_VertexID & 2) == 0 ? 0.0 : 1.0);
  v_world = vec3(mix(u_shadow_box.x, u_shadow_box.z, v_uv.x), 0.0, mix(u_shadow_box.y, u_shadow_box.w, v_uv.y));
  gl_Position = u_view_projection * vec4(v_world, 1.0);
}
