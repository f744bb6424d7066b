#version 330 core
// One bone's soft shadow, splatted into the shadow mask (engine/renderer.cpp): a quad around the
// bone's shadow on the floor, placed in the mask's box. Instanced, no vertex buffer (gl_VertexID).
layout(location = 0) in vec4 i_segment;  // start.xz, end.xz - start.xz: the shadow's spine, metres
layout(location = 1) in vec4 i_shape;    // radius, height at the start, height change, 1 / |segment|²

uniform vec4 u_box;  // min x, min z, max x, max z of the floor the mask covers

out vec2 v_floor;
flat out vec4 v_segment;
flat out vec4 v_shape;

void main() {
  vec2 corner = vec2(gl_VertexID & 1, (gl_VertexID >> 1) & 1);
  float reach = i_shape.x + 0.03 + 0.22 * max(i_shape.y, i_shape.y + i_shape.z);  // the blur grows with height
  vec2 a = i_segment.xy, b = a + i_segment.zw;
  v_floor = mix(min(a, b) - reach, max(a, b) + reach, corner);
  v_segment = i_segment;
  v_shape = i_shape;
  gl_Position = vec4((v_floor - u_box.xy) / (u_box.zw - u_box.xy) * 2.0 - 1.0, 0.0, 1.0);
}
