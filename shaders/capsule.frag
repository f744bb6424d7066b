#version 330 core
// Shading: key light + hemisphere ambient + specular + rim, darkened near the floor (contact
// shading). Styles: 0 solid, 1 hollow (rim only: a missing marker), 2 ghost (ground truth).
in vec3 v_world;
in vec3 v_normal;
in vec4 v_color;
flat in float v_style;

uniform vec3 u_eye;
uniform vec3 u_light_direction;  // towards the light

out vec4 frag_color;

void main() {
  vec3 n = normalize(v_normal);
  vec3 v = normalize(u_eye - v_world);
  vec3 l = normalize(u_light_direction);
  vec3 albedo = pow(v_color.rgb, vec3(2.2));
  float facing = max(dot(n, v), 0.0);
  float rim = pow(1.0 - facing, 3.0);

  if (v_style > 1.5) {  // ghost: translucent, brightest at the silhouette
    vec3 c = albedo * (0.6 + 0.4 * n.y) + 0.25 * rim;
    frag_color = vec4(pow(c, vec3(1.0 / 2.2)), v_color.a * (0.4 + 0.6 * rim));
    return;
  }
  if (v_style > 0.5) {  // hollow: only a ring at the silhouette survives
    float a = smoothstep(0.45, 0.75, 1.0 - facing);
    if (a < 0.02) discard;
    frag_color = vec4(pow(albedo * 1.3, vec3(1.0 / 2.2)), a);
    return;
  }
  vec3 sky = vec3(0.32, 0.38, 0.48);
  vec3 bounce = vec3(0.16, 0.14, 0.12);
  vec3 ambient = mix(bounce, sky, 0.5 + 0.5 * n.y);
  float contact = mix(0.45, 1.0, smoothstep(0.0, 0.4, v_world.y));
  float diffuse = max(dot(n, l), 0.0);
  vec3 h = normalize(l + v);
  float specular = pow(max(dot(n, h), 0.0), 40.0) * 0.3;
  vec3 c = albedo * (ambient * contact + vec3(1.0, 0.95, 0.88) * diffuse * 1.05) + specular + rim * 0.2 * sky;
  c = c / (1.0 + 0.25 * c);  // gentle tone curve keeps highlights from clipping
  frag_color = vec4(pow(c, vec3(1.0 / 2.2)), 1.0);
}
