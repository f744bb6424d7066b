#version 330 core
// Checkered floor (filtered, so it does not shimmer), a metre grid, soft projected capsule shadows
// and distance fog into the sky's horizon colour.
in vec3 v_world;

uniform vec3 u_eye;
uniform vec3 u_horizon;  // linear
const int kMaxCasters = 48;
uniform int u_caster_count;
// Each solid bone's shadow, projected along the light onto the floor by the CPU once per frame
// (engine/renderer.cpp): segment = (start.xz, end.xz - start.xz); shape = (radius, height at the
// start, height change along it, 1 / squared length).
uniform vec4 u_caster_segment[kMaxCasters];
uniform vec4 u_caster_shape[kMaxCasters];
uniform vec4 u_shadow_box;  // min x, min z, max x, max z of all projected shadows

out vec4 frag_color;

float filtered_checker(vec2 p) {  // box-filtered checker (Inigo Quilez)
  vec2 w = max(fwidth(p), vec2(1e-4));
  vec2 i = 2.0 * (abs(fract((p - 0.5 * w) * 0.5) - 0.5) - abs(fract((p + 0.5 * w) * 0.5) - 0.5)) / w;
  return 0.5 - 0.5 * i.x * i.y;
}

// The darkest of the soft capsule shadows over p; a higher bone casts a fainter, blurrier one.
float shadow_at(vec2 p) {
  if (p.x < u_shadow_box.x || p.y < u_shadow_box.y || p.x > u_shadow_box.z || p.y > u_shadow_box.w)
    return 0.0;
  float shadow = 0.0;
  for (int k = 0; k < u_caster_count; ++k) {
    vec4 segment = u_caster_segment[k], shape = u_caster_shape[k];
    vec2 d = p - segment.xy;
    float t = clamp(dot(d, segment.zw) * shape.w, 0.0, 1.0);
    float height = shape.y + shape.z * t;
    float soft = 0.03 + 0.22 * height;
    float s = 1.0 - smoothstep(shape.x - 0.5 * soft, shape.x + soft, length(d - segment.zw * t));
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
