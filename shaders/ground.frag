#version 330 core
// Checkered floor (filtered, so it does not shimmer), a metre grid, soft projected capsule shadows
// and distance fog into the sky's horizon colour.
in vec3 v_world;

uniform vec3 u_eye;
uniform vec3 u_light_direction;
uniform vec3 u_horizon;  // linear
const int kMaxCasters = 48;
uniform int u_caster_count;
uniform vec4 u_caster_from[kMaxCasters];  // xyz, radius
uniform vec4 u_caster_to[kMaxCasters];
uniform vec4 u_shadow_box;  // min x, min z, max x, max z of all projected shadows

out vec4 frag_color;

float filtered_checker(vec2 p) {  // box-filtered checker (Inigo Quilez)
  vec2 w = max(fwidth(p), vec2(1e-4));
  vec2 i = 2.0 * (abs(fract((p - 0.5 * w) * 0.5) - 0.5) - abs(fract((p + 0.5 * w) * 0.5) - 0.5)) / w;
  return 0.5 - 0.5 * i.x * i.y;
}

float shadow_at(vec2 p) {
  if (p.x < u_shadow_box.x || p.y < u_shadow_box.y || p.x > u_shadow_box.z || p.y > u_shadow_box.w)
    return 0.0;
  vec2 slope = u_light_direction.xz / u_light_direction.y;
  float shadow = 0.0;
  for (int k = 0; k < u_caster_count; ++k) {
    vec3 a = u_caster_from[k].xyz, b = u_caster_to[k].xyz;
    vec2 pa = a.xz - slope * a.y, pb = b.xz - slope * b.y;
    vec2 ab = pb - pa;
    float t = clamp(dot(p - pa, ab) / max(dot(ab, ab), 1e-8), 0.0, 1.0);
    float d = length(p - pa - ab * t);
    float height = mix(a.y, b.y, t);
    float r = u_caster_from[k].w;
    float soft = 0.03 + 0.22 * height;
    float s = 1.0 - smoothstep(r - 0.5 * soft, r + soft, d);
    shadow = max(shadow, s * mix(0.8, 0.35, clamp(height / 1.6, 0.0, 1.0)));
  }
  return shadow;
}

void main() {
  vec2 p = v_world.xz;
  float checker = filtered_checker(p * 2.0);  // 0.5 m tiles
  vec3 base = mix(vec3(0.052, 0.056, 0.064), vec3(0.078, 0.082, 0.092), checker);
  vec2 grid = abs(fract(p - 0.5) - 0.5) / max(fwidth(p), vec2(1e-4));
  float line = 1.0 - min(min(grid.x, grid.y), 1.0);
  base = mix(base, vec3(0.13, 0.14, 0.16), 0.6 * line);
  base *= 1.0 - 0.75 * shadow_at(p);
  float distance = length(v_world - u_eye);
  float fog = 1.0 - exp(-pow(distance * 0.045, 2.0));
  vec3 c = mix(base, u_horizon, fog);
  frag_color = vec4(pow(c, vec3(1.0 / 2.2)), 1.0);
}
