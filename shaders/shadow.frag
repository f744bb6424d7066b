#version 330 core
// Darkens the floor under the bones by their soft shadows (a mask splatted on the CPU every frame,
// engine/shadow_mask.h): blended as colour * (1 - alpha), by 0.47 in display space (0.75 in linear
// light), fading with the floor's fog (backdrop.frag) nearly as if the floor had been darkened before it.
in vec3 v_world;
in vec2 v_uv;
uniform vec3 u_eye;
uniform sampler2D u_shadow_mask;
uniform vec2 u_shadow_tile;  // this view's tile of the mask atlas: u offset, u scale
out vec4 frag_color;

float fog_at(vec3 d) {  // as backdrop.frag
  float x = dot(d, d) * (0.045 * 0.045);
  return 1.0 - 1.0 / (1.0 + x + 0.48 * x * x + 0.235 * x * x * x);
}

void main() {
  float darkness = texture(u_shadow_mask, vec2(u_shadow_tile.x + v_uv.x * u_shadow_tile.y, v_uv.y)).r;
  frag_color = vec4(0.0, 0.0, 0.0, 0.47 * darkness * (1.0 - fog_at(v_world - u_eye)));
}
