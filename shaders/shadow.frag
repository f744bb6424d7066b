#version 330 core
// The darkness one bone casts at a floor point; the mask keeps the darkest (GL_MAX blending), so
// overlapping bones do not darken twice where they meet. A higher bone casts a fainter, blurrier one.
in vec2 v_floor;
flat in vec4 v_segment;
flat in vec4 v_shape;
out vec4 darkness;

void main() {
  vec2 d = v_floor - v_segment.xy;
  float t = clamp(dot(d, v_segment.zw) * v_shape.w, 0.0, 1.0);
  float height = v_shape.y + v_shape.z * t;
  float soft = 0.03 + 0.22 * height;
  float s = 1.0 - smoothstep(v_shape.x - 0.5 * soft, v_shape.x + soft, length(d - v_segment.zw * t));
  darkness = vec4(s * mix(0.8, 0.35, clamp(height / 1.6, 0.0, 1.0)));
}
