#include "render/gl_program.h"

#include <glm/gtc/type_ptr.hpp>

#include "core/error.h"

#include <stdexcept>

namespace morphotex::render {

namespace {

GLuint compile(GLenum kind, std::string_view source) {
  const GLuint shader = glCreateShader(kind);
  const char* text = source.data();
  const GLint length = static_cast<GLint>(source.size());
  glShaderSource(shader, 1, &text, &length);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    glDeleteShader(shader);
    throw GlError(std::string("shader does not compile: ") + log);
  }
  return shader;
}

} // namespace

GlProgram::GlProgram(std::string_view vertex_source, std::string_view fragment_source, std::vector<std::string> uniforms,
                     const std::vector<Attribute>& attributes) {
  const GLuint vs = compile(GL_VERTEX_SHADER, vertex_source);
  const GLuint fs = compile(GL_FRAGMENT_SHADER, fragment_source);
  id_ = glCreateProgram();
  glAttachShader(id_, vs);
  glAttachShader(id_, fs);
  glLinkProgram(id_);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(id_, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(id_, sizeof log, nullptr, log);
    glDeleteProgram(id_);
    throw GlError(std::string("program does not link: ") + log);
  }
  for (auto& name : uniforms) {
    const GLint at = glGetUniformLocation(id_, name.c_str());
    if (at < 0) {
      glDeleteProgram(id_);
      throw GlError("the shader program has no uniform '" + name + "' (misspelt, or unused and optimised away)");
    }
    uniforms_.emplace_back(std::move(name), at);
  }
  for (const auto& a : attributes) {
    const GLint at = glGetAttribLocation(id_, a.name.c_str());
    if (at != a.location) {
      glDeleteProgram(id_);
      throw GlError("the shader program's attribute '" + a.name + "' is at location " + std::to_string(at) +
                    ", expected " + std::to_string(a.location));
    }
  }
}

GLint GlProgram::location(std::string_view name) const {
  for (const auto& [n, at] : uniforms_)
    if (n == name) return at;
  throw GlError("uniform '" + std::string(name) + "' was not named when the program was made");
}

GlProgram::~GlProgram() {
  if (id_) glDeleteProgram(id_);
}

void GlProgram::set(std::string_view name, const glm::mat4& value) const {
  glUniformMatrix4fv(location(name), 1, GL_FALSE, glm::value_ptr(value));
}
void GlProgram::set(std::string_view name, const glm::vec2& value) const {
  glUniform2fv(location(name), 1, glm::value_ptr(value));
}
void GlProgram::set(std::string_view name, const glm::vec3& value) const {
  glUniform3fv(location(name), 1, glm::value_ptr(value));
}
void GlProgram::set(std::string_view name, int value) const { glUniform1i(location(name), value); }
void GlProgram::set(std::string_view name, float value) const { glUniform1f(location(name), value); }

} // namespace morphotex::render
