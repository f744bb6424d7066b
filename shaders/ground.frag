#version 330 core
// Checkered floor (filtered, so it does not shimmer), a metre grid, the bones' soft shadows (a mask
// splatted on the CPU every frame, engine/shadow_mask.h) and distance fog into the sky's horizon colour.
// It covers most of the screen, so it is kept cheap for software rasterizers: everything is mixed
// directly in display (sRGB) space, which for these dark, nearly grey tones looks the same as
// mixing in linear light and saves the per-pixel pow() of gamma encoding.
in vec3 v_world;

uniform vec3 u_eye;
uniform vec3 u_horizon_srgb;
uniform sampler2D u_shadow_mask;  // darkness of the bones' shadows over u_shadow_box (engine/shadow_mask.h)
uniform vec4 u_shadow_box;        // min x, min z, max x, max z
uniform vec2 u_shadow_tile;       // this view's tile of the mask atlas: u offset, u scale

out vec4 frag_color;

float filtered_checker(vec2 p, vec2 w) {  // box-filtered over a pixel of w (Inigo Quilez)
  vec2 i = 2.0 * (abs(fract((p - 0.5 * w) * 0.5) - 0.5) - abs(fract((p + 0.5 * w) * 0.5) - 0.5)) / w;
  return 0.5 - 0.5 * i.x * i.y;
}

float shadow_at(vec2 p) {
  vec2 uv = (p - u_shadow_box.xy) / (u_shadow_box.zw - u_shadow_box.xy);
  if (uv.x < 0.0 || uv.y < 0.0 || uv.x > 1.0 || uv.y > 1.0) return 0.0;
  return texture(u_shadow_mask, vec2(u_shadow_tile.x + uv.x * u_shadow_tile.y, uv.y)).r;
}

void main() {
  vec2 p = v_world.xz;
  vec2 w = max(fwidth(p), vec2(1e-4));  // one pixel, in metres
  float checker = filtered_checker(p * 2.0, 2.0 * w);  // 0.5 m tiles
  vec3 base = mix(vec3(0.261, 0.270, 0.287), vec3(0.314, 0.322, 0.339), checker);
  vec2 grid = abs(fract(p - 0.5) - 0.5) * (1.0 / w);
  float line = 1.0 - min(min(grid.x, grid.y), 1.0);
  base = mix(base, vec3(0.396, 0.409, 0.434), 0.6 * line);
  base *= 1.0 - 0.47 * shadow_at(p);  // 1 - 0.75 in linear light
  vec3 d = v_world - u_eye;
  float x = dot(d, d) * (0.045 * 0.045);
  float fog = 1.0 - 1.0 / (1.0 + x + 0.48 * x * x + 0.235 * x * x * x);  // 1 - exp(-x), to ~1e-3
  frag_color = vec4(mix(base, u_horizon_srgb, fog), 1.0);
}
