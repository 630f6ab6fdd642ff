#pragma once
/// GLSL sources of the OSMesa renderer (GLSL 3.30 core). Included only by osmesa_renderer.cc.
///
/// Colour pipeline: albedo in linear RGB (the albedo texture is sRGB and decoded by the sampler),
/// lit by the sun (with shadow map) and a sky term, blended into the dust haze with distance,
/// then exposed, tone-mapped (1 − e^−x) and encoded to sRGB. Location 1 receives linear depth z_C.

namespace rover::sim::shaders {

/// Lighting shared by the terrain and rock fragment shaders.
inline constexpr const char* kLighting = R"(
uniform vec3 u_sun_dir;
uniform vec3 u_sun_rgb;
uniform vec3 u_ambient_rgb;
uniform vec3 u_eye;
uniform vec3 u_horizon_rgb;
uniform vec3 u_zenith_rgb;
uniform float u_haze_m;
uniform float u_exposure;
uniform int u_shadows;
uniform mat4 u_light;
uniform float u_shadow_dist_m;
uniform float u_shadow_texel_m;
uniform sampler2DShadow u_shadow_map;
uniform vec4 u_depth_row;

vec3 Sky(vec3 d) {
  float el = clamp(d.z, 0.0, 1.0);
  vec3 c = mix(u_horizon_rgb, u_zenith_rgb, pow(el, 0.45));
  float cs = max(dot(d, u_sun_dir), 0.0);
  c += u_sun_rgb * (0.10 * pow(cs, 6.0) + 0.25 * pow(cs, 48.0));
  return c;
}

vec3 HazeColour(vec3 d) { return Sky(normalize(vec3(d.xy, 0.02))); }

float ShadowAt(vec3 p, vec3 n) {
  if (u_shadows == 0) return 1.0;
  float dist = length(p - u_eye);
  if (dist > u_shadow_dist_m) return 1.0;
  vec3 q = (u_light * vec4(p + n * (1.5 * u_shadow_texel_m), 1.0)).xyz;
  float t = 0.75 / float(textureSize(u_shadow_map, 0).x);
  float s = 0.25 * (texture(u_shadow_map, q + vec3(-t, -t, 0.0)) +
                    texture(u_shadow_map, q + vec3(t, -t, 0.0)) +
                    texture(u_shadow_map, q + vec3(-t, t, 0.0)) +
                    texture(u_shadow_map, q + vec3(t, t, 0.0)));
  return mix(s, 1.0, smoothstep(0.8 * u_shadow_dist_m, u_shadow_dist_m, dist));
}

vec3 Shade(vec3 p, vec3 n, vec3 albedo, float ao) {
  float ndl = max(dot(n, u_sun_dir), 0.0);
  vec3 sky = u_ambient_rgb * (0.55 + 0.45 * n.z) * ao;
  vec3 c = albedo * (u_sun_rgb * (ndl * ShadowAt(p, n)) + sky);
  vec3 v = p - u_eye;
  float dist = length(v);
  float f = 1.0 - exp(-dist / u_haze_m);
  return mix(c, HazeColour(v / max(dist, 1e-6)), f);
}

vec4 Encode(vec3 c) {
  c = vec3(1.0) - exp(-c * u_exposure);
  return vec4(pow(c, vec3(1.0 / 2.2)), 1.0);
}

float LinearDepth(vec3 p) { return dot(u_depth_row.xyz, p) + u_depth_row.w; }
)";

inline constexpr const char* kTerrainVertex = R"(#version 330 core
layout(location = 0) in ivec3 a_vertex;  // offset x, y in level-0 steps; 1 = skirt vertex
layout(location = 1) in ivec3 i_tile;    // origin cell x, y; cells per step
layout(location = 2) in float i_skirt_z; // height of the skirt's lower edge
uniform sampler2D u_height;
uniform ivec2 u_size;
uniform float u_res;
uniform int u_extend_xy;
uniform mat4 u_view_proj;
out vec3 v_pos;
void main() {
  ivec2 cell = i_tile.xy + a_vertex.xy * i_tile.z;
  ivec2 c = clamp(cell, ivec2(0), u_size - 1);
  float h = a_vertex.z != 0 ? i_skirt_z : texelFetch(u_height, c, 0).r;
  vec2 xy = (vec2(u_extend_xy != 0 ? cell : c) + 0.5) * u_res;
  v_pos = vec3(xy, h);
  gl_Position = u_view_proj * vec4(v_pos, 1.0);
}
)";

inline constexpr const char* kTerrainFragment = R"(
in vec3 v_pos;
layout(location = 0) out vec4 o_colour;
layout(location = 1) out float o_depth;
uniform sampler2D u_albedo;
uniform sampler2D u_normal;
uniform sampler2D u_detail;
uniform vec2 u_extent;
uniform float u_detail_strength;
void main() {
  vec2 uv = clamp(v_pos.xy / u_extent, 0.0, 1.0);
  vec3 albedo = texture(u_albedo, uv).rgb;
  vec3 n = texture(u_normal, uv).xyz * 2.0 - 1.0;
  // beyond the raster (apron): the border colour fades to the scene's mean, facet normals
  vec2 out_m = max(max(-v_pos.xy, v_pos.xy - u_extent), vec2(0.0));
  float outside = length(out_m);
  if (outside > 0.0) {
    albedo = mix(albedo, textureLod(u_albedo, uv, 12.0).rgb, smoothstep(0.0, 25.0, outside));
    vec3 nf = normalize(cross(dFdx(v_pos), dFdy(v_pos)));
    n = nf.z < 0.0 ? -nf : nf;
  }
  n = normalize(n);
  if (u_detail_strength > 0.0) {
    vec4 d1 = texture(u_detail, v_pos.xy * (1.0 / 0.9));
    vec4 d2 = texture(u_detail, v_pos.xy * (1.0 / 6.1) + vec2(0.37, 0.71));
    float g = (d1.r - 0.5) * 0.9 + (d2.r - 0.5) * 0.9;
    albedo *= max(0.0, 1.0 + u_detail_strength * 1.5 * g);
    vec2 dn = (d1.gb - 0.5) * 1.2 + (d2.gb - 0.5) * 0.6;
    n = normalize(n + u_detail_strength * vec3(dn, 0.0));
  }
  o_colour = Encode(Shade(v_pos, n, albedo, 1.0));
  o_depth = LinearDepth(v_pos);
}
)";

inline constexpr const char* kRockVertex = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_colour;
uniform mat4 u_view_proj;
out vec3 v_pos;
out vec3 v_normal;
out vec3 v_colour;
void main() {
  v_pos = a_pos;
  v_normal = a_normal;
  v_colour = a_colour.rgb;
  gl_Position = u_view_proj * vec4(a_pos, 1.0);
}
)";

inline constexpr const char* kRockFragment = R"(
in vec3 v_pos;
in vec3 v_normal;
in vec3 v_colour;
layout(location = 0) out vec4 o_colour;
layout(location = 1) out float o_depth;
uniform sampler2D u_detail;
uniform sampler2D u_height;
uniform ivec2 u_size;
uniform float u_res;
uniform float u_detail_strength;
void main() {
  // facets from the screen-space derivatives, softened toward the smooth vertex normal
  vec3 nf = normalize(cross(dFdx(v_pos), dFdy(v_pos)));
  if (dot(nf, u_eye - v_pos) < 0.0) nf = -nf;
  vec3 n = normalize(mix(nf, normalize(v_normal), 0.35));
  vec3 albedo = v_colour;
  if (u_detail_strength > 0.0) {
    vec3 w = pow(abs(n), vec3(4.0));
    w /= (w.x + w.y + w.z);
    vec4 d = texture(u_detail, v_pos.yz * 2.9) * w.x + texture(u_detail, v_pos.xz * 2.9) * w.y +
             texture(u_detail, v_pos.xy * 2.9) * w.z;
    albedo *= max(0.0, 1.0 + u_detail_strength * 1.6 * (d.r - 0.5));
    n = normalize(n + u_detail_strength * 1.2 * vec3(d.g - 0.5, d.b - 0.5, (d.g - d.b) * 0.5));
  }
  // contact darkening where the rock meets the ground
  ivec2 c = clamp(ivec2(floor(v_pos.xy / u_res)), ivec2(0), u_size - 1);
  float ground = texelFetch(u_height, c, 0).r;
  float ao = mix(0.45, 1.0, smoothstep(0.0, 0.25, v_pos.z - ground));
  o_colour = Encode(Shade(v_pos, n, albedo * mix(0.75, 1.0, ao), ao));
  o_depth = LinearDepth(v_pos);
}
)";

inline constexpr const char* kSkyVertex = R"(#version 330 core
void main() {
  vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
  gl_Position = vec4(p, 0.0, 1.0);  // depth 0 = the far end of the reversed depth range
}
)";

inline constexpr const char* kSkyFragment = R"(
layout(location = 0) out vec4 o_colour;
layout(location = 1) out float o_depth;
uniform mat3 u_R_WC;
uniform vec4 u_k;   // fx, fy, cx, cy
uniform float u_height_px;
void main() {
  vec2 uv = vec2(gl_FragCoord.x, u_height_px - gl_FragCoord.y);
  vec3 d = normalize(u_R_WC * vec3((uv.x - u_k.z) / u_k.x, (uv.y - u_k.w) / u_k.y, 1.0));
  vec3 c = Sky(d);
  // the sun's disc
  c += u_sun_rgb * 4.0 * smoothstep(0.99985, 0.99993, dot(d, u_sun_dir));
  o_colour = Encode(c);
  o_depth = 0.0;
}
)";

inline constexpr const char* kDepthOnlyFragment = R"(#version 330 core
void main() {}
)";

}  // namespace rover::sim::shaders
