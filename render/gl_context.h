#pragma once
// An OSMesa OpenGL 3.3 core context (software, llvmpipe) and the GL entry points rag6d uses, loaded
// through OSMesaGetProcAddress. Internal to render/: include only from renderer.cpp.
#define GL_GLEXT_PROTOTYPES  // declares every entry point, so decltype gives each pointer type
#include <GL/osmesa.h>       // first: it includes GL/gl.h, which glext.h needs

#include <GL/glext.h>

#include <memory>
#include <string>
#include <vector>

namespace rag6d::detail {

// clang-format off
#define RAG6D_GL_FUNCTIONS(X)                                                                                 \
  X(glGetError) X(glGetString) X(glEnable) X(glDepthFunc) X(glViewport) X(glPixelStorei)                      \
  X(glReadBuffer) X(glReadPixels) X(glDrawBuffers) X(glClearBufferfv) X(glDrawElements)                       \
  X(glGenVertexArrays) X(glBindVertexArray) X(glDeleteVertexArrays) X(glGenBuffers) X(glBindBuffer)           \
  X(glBufferData) X(glDeleteBuffers) X(glEnableVertexAttribArray) X(glVertexAttribPointer)                    \
  X(glGenTextures) X(glBindTexture) X(glActiveTexture) X(glTexImage2D) X(glTexParameteri)                     \
  X(glGenerateMipmap) X(glDeleteTextures) X(glGenFramebuffers) X(glBindFramebuffer)                           \
  X(glFramebufferTexture2D) X(glFramebufferRenderbuffer) X(glCheckFramebufferStatus)                          \
  X(glDeleteFramebuffers) X(glGenRenderbuffers) X(glBindRenderbuffer) X(glRenderbufferStorage)                \
  X(glDeleteRenderbuffers) X(glCreateShader) X(glShaderSource) X(glCompileShader) X(glGetShaderiv)            \
  X(glGetShaderInfoLog) X(glDeleteShader) X(glCreateProgram) X(glAttachShader) X(glLinkProgram)               \
  X(glGetProgramiv) X(glGetProgramInfoLog) X(glUseProgram) X(glDeleteProgram) X(glGetUniformLocation)         \
  X(glUniform1i) X(glUniform1f) X(glUniform3f) X(glUniform3fv) X(glUniformMatrix4fv) X(glUniformMatrix3fv)
// clang-format on

struct Gl {
#define RAG6D_GL_DECLARE(name) decltype(&::name) name = nullptr;
  RAG6D_GL_FUNCTIONS(RAG6D_GL_DECLARE)
#undef RAG6D_GL_DECLARE
};

// Owns the OSMesa context; make_current() before any GL call (the current context is per thread).
class GlContext {
 public:
  GlContext();  // throws std::runtime_error when OSMesa cannot give a 3.3 core context
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  void make_current();
  const Gl& gl() const { return gl_; }
  // Throws with `what` and the GL error code if a GL call since the last check failed.
  void check(const char* what) const;

 private:
  std::unique_ptr<osmesa_context, decltype(&OSMesaDestroyContext)> context_{nullptr, &OSMesaDestroyContext};
  std::vector<unsigned char> window_;  // OSMesa needs a colour buffer to make a context current; we draw into FBOs
  Gl gl_;
};

}  // namespace rag6d::detail
