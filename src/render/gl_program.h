#pragma once

#include <epoxy/gl.h>
#include <glm/glm.hpp>

#include <string>
#include <string_view>

namespace morphotex::render {

/// A linked vertex + fragment program. Throws GlError with the
/// driver's log when a shader does not compile or link.
class GlProgram {
public:
  GlProgram(std::string_view vertex_source, std::string_view fragment_source);
  ~GlProgram();
  GlProgram(const GlProgram&) = delete;
  GlProgram& operator=(const GlProgram&) = delete;

  void use() const { glUseProgram(id_); }
  void set(const char* name, const glm::mat4& value) const;
  void set(const char* name, const glm::vec2& value) const;
  void set(const char* name, const glm::vec3& value) const;
  void set(const char* name, int value) const;

private:
  GLuint id_ = 0;
};

} // namespace morphotex::render
