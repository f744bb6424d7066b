#version 330 core
// A vertical gradient by view-ray elevation: horizon (the floor's fog colour) up to the zenith.
// Drawn after the floor, so early depth testing skips every pixel the floor covers.
in vec3 v_ray;
uniform vec3 u_horizon;  // linear
uniform vec3 u_zenith;   // linear
out vec4 frag_color;
void main() {
  float elevation = normalize(v_ray).y;
  vec3 c = mix(u_horizon, u_zenith, smoothstep(0.0, 0.7, elevation));
  frag_color = vec4(pow(c, vec3(1.0 / 2.2)), 1.0);
}
