#pragma once
// GLSL 3.30 core shaders of the renderer. One pass writes every image: colour, object coordinates
// with camera depth, and camera normal with the instance label (multiple render targets).

namespace rag6d::detail {

inline const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;  // model coordinates, mm
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 color;
layout(location = 3) in vec2 uv;
uniform mat4 model_view;   // [R t; 0 1]: model to camera
uniform mat3 normal_matrix;
uniform mat4 projection;   // render/projection.h
out vec3 v_camera;
out vec3 v_model;
out vec3 v_normal;
out vec3 v_color;
out vec2 v_uv;
void main() {
  vec4 camera = model_view * vec4(position, 1.0);
  v_camera = camera.xyz;
  v_model = position;
  v_normal = normal_matrix * normal;
  v_color = color;
  v_uv = uv;
  gl_Position = projection * camera;
}
)";

inline const char* kFragmentShader = R"(#version 330 core
in vec3 v_camera;
in vec3 v_model;
in vec3 v_normal;
in vec3 v_color;
in vec2 v_uv;
layout(location = 0) out vec4 out_color;
layout(location = 1) out vec4 out_coords_depth;  // object coordinates, camera z (mm)
layout(location = 2) out vec4 out_normal_label;  // camera normal, 1 + instance index
uniform int phong;
uniform int textured;
uniform sampler2D albedo_texture;
uniform vec3 coords_offset;
uniform float coords_scale;
uniform float label;
uniform float ambient;
uniform float diffuse;
uniform float specular;
uniform float shininess;
uniform int light_count;
uniform vec3 light_position[8];
uniform vec3 light_color[8];
void main() {
  vec3 n = normalize(v_normal);
  // Mesh v = 0 is the bottom image row; the texture was uploaded top row first.
  vec3 albedo = textured == 1 ? texture(albedo_texture, vec2(v_uv.x, 1.0 - v_uv.y)).rgb : v_color;
  vec3 color = albedo;
  if (phong == 1) {
    vec3 view = normalize(-v_camera);
    vec3 facing = dot(n, view) < 0.0 ? -n : n;  // lit from both sides: scanned meshes are not always closed
    color = ambient * albedo;
    for (int i = 0; i < light_count; ++i) {
      vec3 l = normalize(light_position[i] - v_camera);
      float d = max(dot(facing, l), 0.0);
      float s = d > 0.0 ? pow(max(dot(facing, normalize(l + view)), 0.0), shininess) : 0.0;
      color += light_color[i] * (diffuse * d * albedo + specular * s);
    }
  }
  out_color = vec4(clamp(color, 0.0, 1.0), 1.0);
  out_coords_depth = vec4((v_model - coords_offset) * coords_scale, v_camera.z);
  out_normal_label = vec4(n, label);
}
)";

}  // namespace rag6d::detail
