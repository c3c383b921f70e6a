#version 330 core
// Blinn-Phong with the photo as albedo where the face is textured.
in vec3 v_normal;
in vec3 v_view_position;
in vec2 v_uv;
in vec4 v_fill;
in vec3 v_model_normal;
in vec3 v_camera_view;
in vec3 v_photo_depth;

uniform sampler2D u_photo;
uniform usamplerBuffer u_face_textured; // per face: 1 gets the photo, 2 may where a fragment is seen
                                        // (beside a face that does), 0 never
uniform samplerBuffer u_face_stretch;   // log2 area stretch per face
uniform int u_mode;                     // 0 textured, 1 stretch heat map, 2 flat colour (wireframe pass),
                                        // 3 a further photo: only the faces it textures
uniform vec3 u_untextured_colour;
uniform bool u_fill;                    // faces no photo textures take the fill's colour
uniform vec3 u_tint;                    // this pass's photo's colour, shown where it textures
uniform float u_tint_amount;            // 0: the photo as it is
uniform vec3 u_gain;                    // this pass's photo's colour levels (core::ColourLevels)
uniform vec3 u_offset;
uniform sampler2D u_outside;            // distance in photo pixels to the photo's subject (0 inside)
uniform float u_outline_band;           // photo pixels over which a textured fragment fades out past it; 0: off
uniform vec3 u_flat_colour;
// Where the textured region ends per fragment, not per face (a face flagged 1
// or 2 takes the photo where the photo sees the fragment): the photo's view
// within the grazing angle of the interpolated normal, and the nearest
// surface in the photo's depth map (like a shadow map).
uniform bool u_fragment_edges;
uniform float u_cos_grazing;
uniform sampler2D u_photo_depth_map;
uniform bool u_has_depth_map;
uniform float u_depth_tolerance;       // in the depth map's units

out vec4 frag_colour;

vec3 heat(float t) { // blue (compressed) - white - red (stretched)
  t = clamp(t, -1.0, 1.0);
  return t < 0.0 ? mix(vec3(1.0), vec3(0.15, 0.35, 0.95), -t) : mix(vec3(1.0), vec3(0.9, 0.15, 0.1), t);
}

bool photo_sees() {
  if (-dot(normalize(v_model_normal), normalize(v_camera_view)) < u_cos_grazing) return false;
  // On the photo, where the fragment reads it (its own cameras' coordinate).
  if (any(lessThan(v_uv, vec2(0.0))) || any(greaterThan(v_uv, vec2(1.0)))) return false;
  if (!u_has_depth_map) return true;
  if (any(lessThan(v_photo_depth.xy, vec2(0.0))) || any(greaterThan(v_photo_depth.xy, vec2(1.0)))) return false;
  return v_photo_depth.z <= texture(u_photo_depth_map, v_photo_depth.xy).r + u_depth_tolerance;
}

void main() {
  if (u_mode == 2) {
    frag_colour = vec4(u_flat_colour, 1.0);
    return;
  }
  vec3 n = normalize(v_normal);
  vec3 to_eye = normalize(-v_view_position);
  if (!gl_FrontFacing) n = -n;
  uint flag = texelFetch(u_face_textured, gl_PrimitiveID).r;
  bool textured = u_fragment_edges ? flag != 0u && photo_sees() : flag == 1u;
  // A face beside the photo's own takes it only on the subject, whether or not the outline fades.
  if (textured && flag == 2u && texture(u_outside, v_uv).r > u_outline_band) textured = false;
  // Where no photo reaches: the fill where every corner has its colour, grey elsewhere.
  vec3 bare = u_fill && v_fill.a > 0.999 ? v_fill.rgb : u_untextured_colour;
  if (u_mode == 3 && (!textured || !gl_FrontFacing)) discard;
  vec3 albedo = bare;
  if (u_mode == 1) {
    albedo = heat(texelFetch(u_face_stretch, gl_PrimitiveID).r);
  } else if (textured && gl_FrontFacing) {
    // The face takes the photo, but only where the photo's subject is: past
    // its outline the fragment fades to the untextured colour.
    float keep = 1.0;
    if (u_outline_band > 0.0) keep = 1.0 - smoothstep(0.0, u_outline_band, texture(u_outside, v_uv).r);
    vec3 photo = clamp(texture(u_photo, v_uv).rgb * u_gain + u_offset, 0.0, 1.0);
    albedo = mix(bare, mix(photo, u_tint, u_tint_amount), keep);
  } else if (!gl_FrontFacing) {
    albedo = vec3(0.35, 0.30, 0.40);
  }
  vec3 light = normalize(vec3(0.3, 0.5, 1.0));
  vec3 half_vector = normalize(light + to_eye);
  float diffuse = max(dot(n, light), 0.0);
  float specular = pow(max(dot(n, half_vector), 0.0), 48.0) * 0.15;
  vec3 colour = albedo * (0.28 + 0.72 * diffuse) + vec3(specular);
  frag_colour = vec4(colour, 1.0);
}
