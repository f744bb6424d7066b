#version 330 core
// A square of the floor (y = 0) centred under the camera's focus; no vertex buffer (gl_VertexID).
uniform mat4 u_view_projection;
uniform vec3 u_centre;
uniform float u_half_size;

out vec3 v_world;

void main() {
  vec2 corner = vec2((gl_VertexID & 1) == 0 ? -1.0 : 1.0, (gl_VertexID & 2) == 0 ? -1.0 : 1.0);
  v_world = vec3(u_centre.x + corner.x * u_half_size, 0.0, u_centre.z + corner.y * u_half_size);
  gl_Position = u_view_projection * vec4(v_world, 1.0);
}
