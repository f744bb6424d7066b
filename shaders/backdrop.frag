#version 330 core
// The floor and the sky in one pass over every pixel of the view, which also writes its depth (so
// the view needs no depth clear). The ray through the pixel meets the floor (y = 0, a square around
// the focus) or goes on to the sky. Floor: a checker (filtered, so it does not shimmer), a metre grid
// and distance fog into the horizon colour; the bones' shadows are darkened on top afterwards
// (shadow.frag), so this pass, which covers most of the screen, samples no texture. Everything is
// mixed in display (sRGB) space: for these dark, nearly grey tones it looks the same as linear light
// and saves a per-pixel pow(), which software rasterizers feel.
in vec3 v_ray;
noperspective in float v_floor_depth;  // the floor plane's window depth: affine in screen space

uniform vec3 u_eye;
uniform vec3 u_centre;      // of the floor square
uniform float u_half_size;
uniform vec3 u_horizon_srgb;
uniform vec3 u_zenith_srgb;

out vec4 frag_color;

float filtered_checker(vec2 p, vec2 w) {  // box-filtered over a pixel of w (Inigo Quilez)
  vec2 i = 2.0 * (abs(fract((p - 0.5 * w) * 0.5) - 0.5) - abs(fract((p + 0.5 * w) * 0.5) - 0.5)) / w;
  return 0.5 - 0.5 * i.x * i.y;
}

float fog_at(vec3 d) {  // 1 - exp(-x) to ~1e-3, x growing with the squared distance; as shadow.frag
  float x = dot(d, d) * (0.045 * 0.045);
  return 1.0 - 1.0 / (1.0 + x + 0.48 * x * x + 0.235 * x * x * x);
}

void main() {
  float t = -u_eye.y / min(v_ray.y, -1e-6);  // to the floor plane (far away at and above the horizon)
  vec3 p = u_eye + t * v_ray;
  // One pixel, in metres; computed for sky pixels too, as derivatives need the whole 2x2 quad.
  vec2 w = max(fwidth(p.xz), vec2(1e-4));
  bool on_floor = v_ray.y < 0.0 && max(abs(p.x - u_centre.x), abs(p.z - u_centre.z)) < u_half_size;

  float checker = filtered_checker(p.xz * 2.0, 2.0 * w);  // 0.5 m tiles
  vec3 base = mix(vec3(0.261, 0.270, 0.287), vec3(0.314, 0.322, 0.339), checker);
  vec2 grid = abs(fract(p.xz - 0.5) - 0.5) * (1.0 / w);
  float line = 1.0 - min(min(grid.x, grid.y), 1.0);
  base = mix(base, vec3(0.396, 0.409, 0.434), 0.6 * line);
  vec3 floor_colour = mix(base, u_horizon_srgb, fog_at(p - u_eye));
  vec3 sky_colour = mix(u_horizon_srgb, u_zenith_srgb, smoothstep(0.0, 0.7, v_ray.y * inversesqrt(dot(v_ray, v_ray))));
  frag_color = vec4(on_floor ? floor_colour : sky_colour, 1.0);

  gl_FragDepth = on_floor ? v_floor_depth : 1.0;
}
