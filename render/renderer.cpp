#include "render/renderer.h"

#include <opencv2/imgproc.hpp>

#include <stdexcept>
#include <string>

#include "render/gl_context.h"
#include "render/mesh_geometry.h"
#include "render/projection.h"
#include "render/render_shaders.h"

namespace rag6d {

cv::Mat RenderOutput::mask(int index) const {
  if (labels.empty()) throw std::logic_error("RenderOutput::mask: labels were not rendered (RenderOptions::labels)");
  return labels == index + 1;
}

namespace {

constexpr int kMaxLights = 8;
constexpr int kFloatsPerVertex = 11;  // position 3, normal 3, colour 3, uv 2
const Eigen::Vector3f kUncolouredGrey(0.75f, 0.75f, 0.75f);

struct GpuMesh {
  GLuint vao = 0, vertex_buffer = 0, index_buffer = 0, texture = 0;
  GLsizei index_count = 0;
  BoundingSphere sphere;
};

// The render targets, reallocated when the image size changes.
struct Framebuffer {
  GLuint fbo = 0, color = 0, coords_depth = 0, normal_label = 0, depth = 0;
  int width = 0, height = 0;
};

std::vector<float> interleave(const Mesh& mesh) {
  std::vector<float> data;
  data.reserve(mesh.vertices.size() * kFloatsPerVertex);
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3f& c = mesh.has_colors() ? mesh.colors[i] : kUncolouredGrey;
    const Eigen::Vector2f uv = mesh.uvs.empty() ? Eigen::Vector2f::Zero() : mesh.uvs[i];
    for (float v : {mesh.vertices[i].x(), mesh.vertices[i].y(), mesh.vertices[i].z(), mesh.normals[i].x(),
                    mesh.normals[i].y(), mesh.normals[i].z(), c.x(), c.y(), c.z(), uv.x(), uv.y()})
      data.push_back(v);
  }
  return data;
}

}  // namespace

struct Renderer::Impl {
  detail::GlContext context;
  GLuint program = 0;
  std::vector<GpuMesh> meshes;
  std::vector<GLuint> textures;  // upload_texture(), shared by any instance
  Framebuffer framebuffer;

  const detail::Gl& gl() const { return context.gl(); }

  GLuint compile(GLenum type, const char* source, const char* name) {
    const GLuint shader = gl().glCreateShader(type);
    gl().glShaderSource(shader, 1, &source, nullptr);
    gl().glCompileShader(shader);
    GLint ok = 0;
    gl().glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048];
      gl().glGetShaderInfoLog(shader, sizeof log, nullptr, log);
      throw std::runtime_error(std::string("renderer: the ") + name + " shader does not compile: " + log);
    }
    return shader;
  }

  void build_program() {
    const GLuint vs = compile(GL_VERTEX_SHADER, detail::kVertexShader, "vertex");
    const GLuint fs = compile(GL_FRAGMENT_SHADER, detail::kFragmentShader, "fragment");
    program = gl().glCreateProgram();
    gl().glAttachShader(program, vs);
    gl().glAttachShader(program, fs);
    gl().glLinkProgram(program);
    gl().glDeleteShader(vs);
    gl().glDeleteShader(fs);
    GLint ok = 0;
    gl().glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048];
      gl().glGetProgramInfoLog(program, sizeof log, nullptr, log);
      throw std::runtime_error(std::string("renderer: the shaders do not link: ") + log);
    }
  }

  GLuint attach_texture(GLenum attachment, GLint internal_format, GLenum format, GLenum type) {
    GLuint texture = 0;
    gl().glGenTextures(1, &texture);
    gl().glBindTexture(GL_TEXTURE_2D, texture);
    gl().glTexImage2D(GL_TEXTURE_2D, 0, internal_format, framebuffer.width, framebuffer.height, 0, format, type,
                      nullptr);
    gl().glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl().glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl().glFramebufferTexture2D(GL_FRAMEBUFFER, attachment, GL_TEXTURE_2D, texture, 0);
    return texture;
  }

  void release_framebuffer() {
    Framebuffer& f = framebuffer;
    if (!f.fbo) return;
    const GLuint textures[] = {f.color, f.coords_depth, f.normal_label};
    gl().glDeleteTextures(3, textures);
    gl().glDeleteRenderbuffers(1, &f.depth);
    gl().glDeleteFramebuffers(1, &f.fbo);
    f = Framebuffer{};
  }

  void ensure_framebuffer(int width, int height) {
    if (framebuffer.fbo && framebuffer.width == width && framebuffer.height == height) return;
    release_framebuffer();
    Framebuffer& f = framebuffer;
    f.width = width;
    f.height = height;
    gl().glGenFramebuffers(1, &f.fbo);
    gl().glBindFramebuffer(GL_FRAMEBUFFER, f.fbo);
    f.color = attach_texture(GL_COLOR_ATTACHMENT0, GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE);
    f.coords_depth = attach_texture(GL_COLOR_ATTACHMENT1, GL_RGBA32F, GL_RGBA, GL_FLOAT);
    f.normal_label = attach_texture(GL_COLOR_ATTACHMENT2, GL_RGBA32F, GL_RGBA, GL_FLOAT);
    gl().glGenRenderbuffers(1, &f.depth);
    gl().glBindRenderbuffer(GL_RENDERBUFFER, f.depth);
    gl().glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, width, height);
    gl().glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, f.depth);
    const GLenum targets[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    gl().glDrawBuffers(3, targets);
    if (gl().glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("renderer: cannot create a " + std::to_string(width) + "x" + std::to_string(height) +
                               " framebuffer with float render targets");
    context.check("creating the framebuffer");
  }

  GLint uniform(const char* name) const { return gl().glGetUniformLocation(program, name); }

  void set_frame_uniforms(const Intrinsics& camera, const RenderOptions& options) {
    const Eigen::Matrix4f projection = gl_projection(camera, options.near_mm, options.far_mm).cast<float>();
    gl().glUniformMatrix4fv(uniform("projection"), 1, GL_FALSE, projection.data());  // Eigen is column-major, as GL
    const Lighting& l = options.lighting;
    if (l.lights.size() > kMaxLights) throw std::invalid_argument("renderer: at most 8 lights");
    gl().glUniform1i(uniform("phong"), l.phong ? 1 : 0);
    gl().glUniform1f(uniform("ambient"), static_cast<float>(l.ambient));
    gl().glUniform1f(uniform("diffuse"), static_cast<float>(l.diffuse));
    gl().glUniform1f(uniform("specular"), static_cast<float>(l.specular));
    gl().glUniform1f(uniform("shininess"), static_cast<float>(l.shininess));
    gl().glUniform1i(uniform("light_count"), static_cast<int>(l.lights.size()));
    std::vector<float> positions, colors;
    for (const Light& light : l.lights)
      for (int k = 0; k < 3; ++k) {
        positions.push_back(static_cast<float>(light.position[k]));
        colors.push_back(static_cast<float>(light.color[k]));
      }
    if (!l.lights.empty()) {
      gl().glUniform3fv(uniform("light_position"), static_cast<GLsizei>(l.lights.size()), positions.data());
      gl().glUniform3fv(uniform("light_color"), static_cast<GLsizei>(l.lights.size()), colors.data());
    }
    gl().glUniform1i(uniform("albedo_texture"), 0);
  }

  void draw(const RenderInstance& instance, int index, const RenderOptions& options) {
    if (instance.mesh.index < 0 || instance.mesh.index >= static_cast<int>(meshes.size()))
      throw std::invalid_argument("renderer: instance " + std::to_string(index) + " has an invalid mesh handle " +
                                  std::to_string(instance.mesh.index));
    const GpuMesh& mesh = meshes[instance.mesh.index];
    Eigen::Matrix4f model_view = Eigen::Matrix4f::Identity();
    model_view.topLeftCorner<3, 3>() = instance.pose.R.cast<float>();
    model_view.topRightCorner<3, 1>() = instance.pose.t.cast<float>();
    const Eigen::Matrix3f normal_matrix = instance.pose.R.cast<float>();  // a rotation: its own inverse transpose
    gl().glUniformMatrix4fv(uniform("model_view"), 1, GL_FALSE, model_view.data());
    gl().glUniformMatrix3fv(uniform("normal_matrix"), 1, GL_FALSE, normal_matrix.data());
    const bool normalized = options.object_coords == ObjectCoords::Normalized;
    Eigen::Vector3f offset = Eigen::Vector3f::Zero();
    if (normalized) offset = mesh.sphere.center.cast<float>();
    gl().glUniform3f(uniform("coords_offset"), offset.x(), offset.y(), offset.z());
    gl().glUniform1f(uniform("coords_scale"), normalized ? static_cast<float>(1.0 / mesh.sphere.radius) : 1.f);
    gl().glUniform1f(uniform("label"), static_cast<float>(index + 1));
    if (instance.texture.index >= static_cast<int>(textures.size()))
      throw std::invalid_argument("renderer: instance " + std::to_string(index) + " has an invalid texture handle " +
                                  std::to_string(instance.texture.index));
    const GLuint texture = instance.texture.index >= 0 ? textures[instance.texture.index] : mesh.texture;
    gl().glUniform1i(uniform("textured"), texture ? 1 : 0);
    gl().glActiveTexture(GL_TEXTURE0);
    gl().glBindTexture(GL_TEXTURE_2D, texture);
    gl().glBindVertexArray(mesh.vao);
    gl().glDrawElements(GL_TRIANGLES, mesh.index_count, GL_UNSIGNED_INT, nullptr);
  }

  GLuint create_texture(const cv::Mat& bgr) {
    const cv::Mat texture = bgr.isContinuous() ? bgr : bgr.clone();
    GLuint id = 0;
    gl().glGenTextures(1, &id);
    gl().glBindTexture(GL_TEXTURE_2D, id);
    gl().glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl().glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, texture.cols, texture.rows, 0, GL_BGR, GL_UNSIGNED_BYTE, texture.data);
    gl().glGenerateMipmap(GL_TEXTURE_2D);
    gl().glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    gl().glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    return id;
  }

  cv::Mat read(GLenum attachment, int type, GLenum format, GLenum gl_type) {
    cv::Mat image(framebuffer.height, framebuffer.width, type);
    gl().glReadBuffer(attachment);
    gl().glReadPixels(0, 0, framebuffer.width, framebuffer.height, format, gl_type, image.data);
    return image;  // GL row 0 is image row 0: the projection does not flip y (render/projection.h)
  }
};

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {
  impl_->build_program();
  impl_->context.check("building the shaders");
}

Renderer::~Renderer() {
  try {
    impl_->context.make_current();
  } catch (const std::exception&) {
    return;  // the context is gone with its objects; OSMesaDestroyContext still runs
  }
  const detail::Gl& gl = impl_->gl();
  for (GpuMesh& m : impl_->meshes) {
    gl.glDeleteVertexArrays(1, &m.vao);
    gl.glDeleteBuffers(1, &m.vertex_buffer);
    gl.glDeleteBuffers(1, &m.index_buffer);
    if (m.texture) gl.glDeleteTextures(1, &m.texture);
  }
  if (!impl_->textures.empty())
    gl.glDeleteTextures(static_cast<GLsizei>(impl_->textures.size()), impl_->textures.data());
  impl_->release_framebuffer();
  gl.glDeleteProgram(impl_->program);
}

std::string Renderer::backend() const {
  impl_->context.make_current();
  auto text = [&](GLenum name) { return std::string(reinterpret_cast<const char*>(impl_->gl().glGetString(name))); };
  return text(GL_RENDERER) + ", " + text(GL_VERSION);
}

MeshHandle Renderer::upload(const Mesh& mesh) {
  if (mesh.vertices.empty() || mesh.faces.empty()) throw std::invalid_argument("renderer: cannot upload an empty mesh");
  if (mesh.normals.size() != mesh.vertices.size())
    throw std::invalid_argument("renderer: the mesh needs one normal per vertex (load_mesh provides them)");
  impl_->context.make_current();
  const detail::Gl& gl = impl_->gl();
  GpuMesh g;
  g.sphere = bounding_sphere(mesh.vertices);
  gl.glGenVertexArrays(1, &g.vao);
  gl.glBindVertexArray(g.vao);
  const std::vector<float> vertices = interleave(mesh);
  gl.glGenBuffers(1, &g.vertex_buffer);
  gl.glBindBuffer(GL_ARRAY_BUFFER, g.vertex_buffer);
  gl.glBufferData(GL_ARRAY_BUFFER, vertices.size() * sizeof(float), vertices.data(), GL_STATIC_DRAW);
  const int sizes[] = {3, 3, 3, 2};
  size_t offset = 0;
  for (GLuint location = 0; location < 4; ++location) {
    gl.glEnableVertexAttribArray(location);
    gl.glVertexAttribPointer(location, sizes[location], GL_FLOAT, GL_FALSE, kFloatsPerVertex * sizeof(float),
                             reinterpret_cast<const void*>(offset * sizeof(float)));
    offset += sizes[location];
  }
  gl.glGenBuffers(1, &g.index_buffer);
  gl.glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.index_buffer);
  gl.glBufferData(GL_ELEMENT_ARRAY_BUFFER, mesh.faces.size() * sizeof(Eigen::Vector3i), mesh.faces.data(),
                  GL_STATIC_DRAW);
  g.index_count = static_cast<GLsizei>(mesh.faces.size() * 3);
  gl.glBindVertexArray(0);
  if (mesh.has_texture()) g.texture = impl_->create_texture(mesh.texture);
  impl_->context.check("uploading a mesh");
  impl_->meshes.push_back(g);
  return MeshHandle{static_cast<int>(impl_->meshes.size()) - 1};
}

TextureHandle Renderer::upload_texture(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw std::invalid_argument("renderer: a texture must be a CV_8UC3 image");
  impl_->context.make_current();
  impl_->textures.push_back(impl_->create_texture(bgr));
  impl_->context.check("uploading a texture");
  return TextureHandle{static_cast<int>(impl_->textures.size()) - 1};
}

RenderOutput Renderer::render(const Intrinsics& camera, const std::vector<RenderInstance>& instances,
                              const RenderOptions& options) {
  if (camera.width <= 0 || camera.height <= 0 || camera.fx <= 0 || camera.fy <= 0)
    throw std::invalid_argument("renderer: the intrinsics need a positive image size and focal lengths");
  if (!(options.near_mm > 0 && options.far_mm > options.near_mm))
    throw std::invalid_argument("renderer: need 0 < near_mm < far_mm");
  Impl& r = *impl_;
  r.context.make_current();
  const detail::Gl& gl = r.gl();
  r.ensure_framebuffer(camera.width, camera.height);
  gl.glBindFramebuffer(GL_FRAMEBUFFER, r.framebuffer.fbo);
  gl.glViewport(0, 0, camera.width, camera.height);
  gl.glEnable(GL_DEPTH_TEST);
  gl.glDepthFunc(GL_LESS);
  const float background[4] = {options.background_bgr[2] / 255.f, options.background_bgr[1] / 255.f,
                               options.background_bgr[0] / 255.f, 1.f};
  const float zero[4] = {0, 0, 0, 0};
  gl.glClearBufferfv(GL_COLOR, 0, background);
  gl.glClearBufferfv(GL_COLOR, 1, zero);
  gl.glClearBufferfv(GL_COLOR, 2, zero);
  const float far_depth = 1.f;
  gl.glClearBufferfv(GL_DEPTH, 0, &far_depth);
  gl.glUseProgram(r.program);
  r.set_frame_uniforms(camera, options);
  for (size_t i = 0; i < instances.size(); ++i) r.draw(instances[i], static_cast<int>(i), options);
  r.context.check("rendering");

  RenderOutput out;
  gl.glPixelStorei(GL_PACK_ALIGNMENT, 1);
  if (options.rgb) out.rgb = r.read(GL_COLOR_ATTACHMENT0, CV_8UC3, GL_BGR, GL_UNSIGNED_BYTE);
  if (options.depth || options.coords) {
    const cv::Mat coords_depth = r.read(GL_COLOR_ATTACHMENT1, CV_32FC4, GL_RGBA, GL_FLOAT);
    if (options.coords) cv::cvtColor(coords_depth, out.coords, cv::COLOR_BGRA2BGR);  // drops channel 3, keeps order
    if (options.depth) cv::extractChannel(coords_depth, out.depth, 3);
  }
  if (options.normals || options.labels) {
    const cv::Mat normal_label = r.read(GL_COLOR_ATTACHMENT2, CV_32FC4, GL_RGBA, GL_FLOAT);
    if (options.normals) cv::cvtColor(normal_label, out.normals, cv::COLOR_BGRA2BGR);
    if (options.labels) {
      cv::Mat label;
      cv::extractChannel(normal_label, label, 3);
      label.convertTo(out.labels, CV_32S);
      out.object_ids = cv::Mat::zeros(out.labels.size(), CV_32S);
      for (size_t i = 0; i < instances.size(); ++i)
        out.object_ids.setTo(instances[i].object_id, out.labels == int(i + 1));
    }
  }
  r.context.check("reading the images");
  return out;
}

}  // namespace rag6d
