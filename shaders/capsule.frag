#version 330 core
// The capsule itself, ray cast from the eye through this pixel of its box: exact silhouette, normal
// and depth at any size. Shading: key light + hemisphere ambient + specular + rim, darkened near the
// floor (contact shading). Styles: 0 solid, 1 hollow (rim only: a missing marker), 2 ghost (ground truth).
in vec3 v_world;
flat in vec3 v_from;
flat in vec3 v_to;
flat in float v_radius;
flat in vec4 v_color;
flat in float v_style;

uniform mat4 u_view_projection;
uniform vec3 u_eye;
uniform vec3 u_light_direction;  // towards the light
uniform bool u_coverage;         // multisampling: silhouette pixels give their coverage as alpha (alpha to coverage)
uniform float u_pixel_size;      // a pixel's width at unit distance: 2 tan(fov_y / 2) / viewport height

out vec4 frag_color;

// Distance along the unit ray o + t d to the sphere (c, r), or -1 if it misses.
float hit_sphere(vec3 o, vec3 d, vec3 c, float r) {
  vec3 co = o - c;
  float b = dot(co, d);
  float h = b * b - dot(co, co) + r * r;
  return h < 0.0 ? -1.0 : -b - sqrt(h);
}

// Distance to the capsule (segment a-b swept by r), or -1. The capsule lies inside the infinite
// cylinder around a-b: a ray that misses the cylinder misses it; a cylinder hit beyond either end
// means the ray meets that end's sphere, if anything.
float hit_capsule(vec3 o, vec3 d, vec3 a, vec3 b, float r) {
  vec3 ab = b - a, ao = o - a;
  float ab2 = dot(ab, ab);
  if (ab2 < 1e-10) return hit_sphere(o, d, a, r);
  float abd = dot(ab, d), abo = dot(ab, ao);
  float qa = ab2 - abd * abd;  // ab2 * |d across the axis|^2
  if (qa < 1e-10 * ab2) return hit_sphere(o, d, abd > 0.0 ? a : b, r);  // along the axis: the near end
  float qb = ab2 * dot(ao, d) - abo * abd;
  float qc = ab2 * dot(ao, ao) - abo * abo - r * r * ab2;
  float h = qb * qb - qa * qc;
  if (h < 0.0) return -1.0;
  float t = (-qb - sqrt(h)) / qa;
  float along = abo + t * abd;  // ab2 * (position of the hit along a-b)
  if (along > 0.0 && along < ab2) return t;
  return hit_sphere(o, d, along <= 0.0 ? a : b, r);
}

// Where the ray o + t d (t >= 0) passes closest to the segment a-b: the point on each; their distance.
float closest_approach(vec3 o, vec3 d, vec3 a, vec3 b, out vec3 on_ray, out vec3 on_axis) {
  vec3 ab = b - a, ao = o - a;
  float ab2 = dot(ab, ab), abd = dot(ab, d), abo = dot(ab, ao), dao = dot(d, ao);
  float across = ab2 - abd * abd;
  float s = across > 1e-10 * ab2 ? clamp((abo - dao * abd) / across, 0.0, 1.0) : 0.0;
  float t = max(s * abd - dao, 0.0);
  s = ab2 > 1e-10 ? clamp((abo + t * abd) / ab2, 0.0, 1.0) : 0.0;
  on_ray = o + t * d;
  on_axis = a + s * ab;
  return distance(on_ray, on_axis);
}

void main() {
  vec3 d = normalize(v_world - u_eye);
  float t = hit_capsule(u_eye, d, v_from, v_to, v_radius);
  vec3 p, n;
  float coverage = 1.0;
  if (u_coverage) {  // how far inside the silhouette, in pixels: 0.5 at the edge
    vec3 on_ray, on_axis;
    float outside = closest_approach(u_eye, d, v_from, v_to, on_ray, on_axis) - v_radius;
    coverage = clamp(0.5 - outside / (u_pixel_size * distance(u_eye, on_ray)), 0.0, 1.0);
    if (t < 0.0 && coverage <= 0.0) discard;
    n = normalize(on_ray - on_axis);  // a near miss is shaded as the silhouette it just misses
    p = on_axis + v_radius * n;
  } else if (t < 0.0) {
    discard;
  }
  if (t >= 0.0) {
    p = u_eye + t * d;
    vec3 ab = v_to - v_from;
    float along = clamp(dot(p - v_from, ab) / max(dot(ab, ab), 1e-10), 0.0, 1.0);
    n = normalize(p - v_from - along * ab);
  }
  vec4 clip = u_view_projection * vec4(p, 1.0);
  gl_FragDepth = 0.5 * clip.z / clip.w + 0.5;

  vec3 v = -d;
  vec3 l = normalize(u_light_direction);
  vec3 albedo = pow(v_color.rgb, vec3(2.2));
  float facing = clamp(dot(n, v), 0.0, 1.0);  // pow() of a negative 1 - facing would be NaN
  float rim = pow(1.0 - facing, 3.0);

  if (v_style > 1.5) {  // ghost: translucent, brightest at the silhouette
    vec3 c = albedo * (0.6 + 0.4 * n.y) + 0.25 * rim;
    frag_color = vec4(pow(c, vec3(1.0 / 2.2)), coverage * v_color.a * (0.4 + 0.6 * rim));
    return;
  }
  if (v_style > 0.5) {  // hollow: only a ring at the silhouette survives
    float a = smoothstep(0.45, 0.75, 1.0 - facing);
    if (a < 0.02) discard;
    frag_color = vec4(pow(albedo * 1.3, vec3(1.0 / 2.2)), coverage * a);
    return;
  }
  vec3 sky = vec3(0.32, 0.38, 0.48);
  vec3 bounce = vec3(0.16, 0.14, 0.12);
  vec3 ambient = mix(bounce, sky, 0.5 + 0.5 * n.y);
  float contact = mix(0.45, 1.0, smoothstep(0.0, 0.4, p.y));
  float diffuse = max(dot(n, l), 0.0);
  vec3 h = normalize(l + v);
  float specular = pow(max(dot(n, h), 0.0), 40.0) * 0.3;
  vec3 c = albedo * (ambient * contact + vec3(1.0, 0.95, 0.88) * diffuse * 1.05) + specular + rim * 0.2 * sky;
  c = c / (1.0 + 0.25 * c);  // gentle tone curve keeps highlights from clipping
  frag_color = vec4(pow(c, vec3(1.0 / 2.2)), coverage);
}
