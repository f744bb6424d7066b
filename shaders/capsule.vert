#version 330 core
// One instanced capsule (a bone) or sphere (a joint: from == to). The unit mesh stores a direction
// on the unit sphere and which end it belongs to; the capsule's own frame has +Y along the bone.
layout(location = 0) in vec4 a_direction_end;  // xyz unit direction, w: 0 at `from`, 1 at `to`
layout(location = 1) in vec4 i_from_radius;
layout(location = 2) in vec4 i_to_style;
layout(location = 3) in vec4 i_color;

uniform mat4 u_view_projection;

out vec3 v_world;
out vec3 v_normal;
out vec4 v_color;
flat out float v_style;

void main() {
  vec3 from = i_from_radius.xyz;
  vec3 axis = i_to_style.xyz - from;
  float len = length(axis);
  vec3 y = len > 1e-6 ? axis / len : vec3(0.0, 1.0, 0.0);
  vec3 helper = abs(y.y) < 0.99 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
  vec3 x = normalize(cross(helper, y));
  vec3 z = cross(x, y);
  vec3 n = x * a_direction_end.x + y * a_direction_end.y + z * a_direction_end.z;
  v_world = from + axis * a_direction_end.w + i_from_radius.w * n;
  v_normal = n;
  v_color = i_color;
  v_style = i_to_style.w;
  gl_Position = u_view_projection * vec4(v_world, 1.0);
}
