#version 330 core
// One triangle that covers the viewport (gl_VertexID 0..2). The view ray and the floor plane's
// window depth are affine across the screen, so they are computed per vertex and interpolated.
uniform mat4 u_inverse_view_projection;
uniform vec3 u_floor_depth;  // window depth of the floor plane = dot(u_floor_depth, (ndc.x, ndc.y, 1))
out vec3 v_ray;
noperspective out float v_floor_depth;
void main() {
  vec2 ndc = vec2((gl_VertexID == 1) ? 3.0 : -1.0, (gl_VertexID == 2) ? 3.0 : -1.0);
  vec4 near_point = u_inverse_view_projection * vec4(ndc, -1.0, 1.0);
  vec4 far_point = u_inverse_view_projection * vec4(ndc, 1.0, 1.0);
  v_ray = far_point.xyz / far_point.w - near_point.xyz / near_point.w;
  v_floor_depth = dot(u_floor_depth, vec3(ndc, 1.0));
  gl_Position = vec4(ndc, 0.0, 1.0);
}
