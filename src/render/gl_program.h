#pragma once

#include <epoxy/gl.h>
#include <glm/glm.hpp>

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace morphotex::render {

/// A linked vertex + fragment program whose uniforms and attributes are
/// resolved once, at link time: a name the shaders do not have (misspelt, or
/// optimised away as unused) throws GlError there, instead of a silent -1 at
/// every draw. Throws GlError with the driver's log when a shader does not
/// compile or link.
class GlProgram {
public:
  struct Attribute {
    std::string name;
    GLint location; ///< the shader's layout(location = ...)
  };
  GlProgram(std::string_view vertex_source, std::string_view fragment_source, std::vector<std::string> uniforms,
            const std::vector<Attribute>& attributes);
  ~GlProgram();
  GlProgram(const GlProgram&) = delete;
  GlProgram& operator=(const GlProgram&) = delete;

  void use() const { glUseProgram(id_); }
  /// \throw GlError for a uniform not named at construction (a bug in the caller)
  void set(std::string_view name, const glm::mat4& value) const;
  void set(std::string_view name, const glm::vec2& value) const;
  void set(std::string_view name, const glm::vec3& value) const;
  void set(std::string_view name, int value) const;
  void set(std::string_view name, float value) const;
  /// Not a value of any GLSL type: refused at compile time instead of a silent int conversion.
  void set(std::string_view name, double value) const = delete;

private:
  [[nodiscard]] GLint location(std::string_view name) const;

  GLuint id_ = 0;
  std::vector<std::pair<std::string, GLint>> uniforms_; ///< a handful: a linear search is the fastest
};

} // namespace morphotex::render
