#version 330 core
// One instanced capsule (a bone) or sphere (a joint: from == to), drawn as the box around it: the
// fragment shader casts the view ray at the exact capsule (capsule.frag). Eight corners per
// instance instead of a tessellated mesh: vertex work is single-threaded in software rasterizers.
// The box's frame has +Y along the bone; only its back faces are drawn (front faces culled), which
// cover the capsule's silhouette once, also when the eye is inside the box.
layout(location = 0) in vec3 a_corner;  // a corner of the cube [-1, 1]^3
layout(location = 1) in vec4 i_from_radius;
layout(location = 2) in vec4 i_to_style;
layout(location = 3) in vec4 i_color;

uniform mat4 u_view_projection;
uniform bool u_coverage;  // multisampling: the box grows a little for the silhouette's outer half pixel

out vec3 v_world;
flat out vec3 v_from;
flat out vec3 v_to;
flat out float v_radius;
flat out vec4 v_color;
flat out float v_style;

void main() {
  vec3 from = i_from_radius.xyz, to = i_to_style.xyz;
  float radius = i_from_radius.w;
  float reach = u_coverage ? 1.15 * radius : radius;
  vec3 axis = to - from;
  float len = length(axis);
  vec3 y = len > 1e-6 ? axis / len : vec3(0.0, 1.0, 0.0);
  vec3 helper = abs(y.y) < 0.99 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
  vec3 x = normalize(cross(helper, y));
  vec3 z = cross(x, y);
  v_world = 0.5 * (from + to) + reach * (a_corner.x * x + a_corner.z * z) + (0.5 * len + reach) * a_corner.y * y;
  v_from = from;
  v_to = to;
  v_radius = radius;
  v_color = i_color;
  v_style = i_to_style.w;
  gl_Position = u_view_projection * vec4(v_world, 1.0);
}
