#version 330 core
// Per-vertex affine cameras: the photo coordinate of each vertex is
// M_i v_i + c_i, evaluated here so that a new snapshot is only an upload.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_camera_row0; // m00 m01 m02 c0
layout(location = 3) in vec4 a_camera_row1; // m10 m11 m12 c1
layout(location = 4) in vec4 a_fill;        // the fill's colour (alpha 1 where it has one)

uniform mat4 u_model_view;
uniform mat4 u_projection;
uniform vec2 u_photo_size; // pixels
// The photo's global camera as a clip transform (MeshView::set_photo_camera):
// x, y over the photo, z the depth along its viewing direction.
uniform mat4 u_photo_view;

out vec3 v_normal;
out vec3 v_view_position;
out vec2 v_uv;
out vec4 v_fill;
out vec3 v_model_normal;
out vec3 v_camera_view;  // the vertex's own camera's viewing direction (not normalised)
out vec3 v_photo_depth;  // under the photo's global camera: x, y in [0, 1] over its depth map, z the depth in [0, 1]
// Equal depths in every pass: further photos are drawn over the first with GL_LEQUAL.
invariant gl_Position;

void main() {
  vec4 view_position = u_model_view * vec4(a_position, 1.0);
  v_view_position = view_position.xyz;
  v_normal = mat3(u_model_view) * a_normal;
  vec2 pixel = vec2(dot(a_camera_row0.xyz, a_position) + a_camera_row0.w,
                    dot(a_camera_row1.xyz, a_position) + a_camera_row1.w);
  v_uv = pixel / u_photo_size; // rows are uploaded top first, so t = y / H
  v_fill = a_fill;
  v_model_normal = a_normal;
  v_camera_view = cross(a_camera_row0.xyz, a_camera_row1.xyz);
  v_photo_depth = (u_photo_view * vec4(a_position, 1.0)).xyz * 0.5 + 0.5;
  gl_Position = u_projection * view_position;
}
