#version 330 core
// Blinn-Phong with the photo as albedo where the face is textured.
in vec3 v_normal;
in vec3 v_view_position;
in vec2 v_uv;
in vec4 v_fill;

uniform sampler2D u_photo;
uniform usamplerBuffer u_face_textured; // 1 per face: gets the photo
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

out vec4 frag_colour;

vec3 heat(float t) { // blue (compressed) - white - red (stretched)
  t = clamp(t, -1.0, 1.0);
  return t < 0.0 ? mix(vec3(1.0), vec3(0.15, 0.35, 0.95), -t) : mix(vec3(1.0), vec3(0.9, 0.15, 0.1), t);
}

void main() {
  if (u_mode == 2) {
    frag_colour = vec4(u_flat_colour, 1.0);
    return;
  }
  vec3 n = normalize(v_normal);
  vec3 to_eye = normalize(-v_view_position);
  if (!gl_FrontFacing) n = -n;
  bool textured = texelFetch(u_face_textured, gl_PrimitiveID).r != 0u;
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
