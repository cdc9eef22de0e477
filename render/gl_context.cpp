#include "render/gl_context.h"

#include <cstdio>
#include <stdexcept>

namespace rag6d::detail {

GlContext::GlContext() : window_(4) {
  // Attribute, value pairs.
  // clang-format off
  const int attributes[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                            OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                            OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  // clang-format on
  context_.reset(OSMesaCreateContextAttribs(attributes, nullptr));
  if (!context_)
    throw std::runtime_error(
        "OSMesa cannot create an OpenGL 3.3 core context (OSMesaCreateContextAttribs failed); rag6d needs "
        "Mesa's libOSMesa with the llvmpipe driver (Debian: libosmesa6); if set, GALLIUM_DRIVER must name "
        "llvmpipe or softpipe and MESA_GL_VERSION_OVERRIDE must be 3.3 or higher");
  make_current();
#define RAG6D_GL_LOAD(name)                                                     \
  gl_.name = reinterpret_cast<decltype(gl_.name)>(OSMesaGetProcAddress(#name)); \
  if (!gl_.name) throw std::runtime_error("OSMesa has no OpenGL entry point " #name);
  RAG6D_GL_FUNCTIONS(RAG6D_GL_LOAD)
#undef RAG6D_GL_LOAD
}

void GlContext::make_current() {
  if (!OSMesaMakeCurrent(context_.get(), window_.data(), GL_UNSIGNED_BYTE, 1, 1))
    throw std::runtime_error("OSMesaMakeCurrent failed");
}

void GlContext::check(const char* what) const {
  const GLenum error = gl_.glGetError();
  if (error != GL_NO_ERROR)
    throw std::runtime_error(std::string("OpenGL error 0x") + [&] {
      char hex[16];
      std::snprintf(hex, sizeof hex, "%04x", error);
      return std::string(hex);
    }() + " in " + what);
}

}  // namespace rag6d::detail
