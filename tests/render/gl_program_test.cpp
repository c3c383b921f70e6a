// Shader programs in a real OpenGL 3.3 core context (a hidden GLFW window;
// ctest runs this under xvfb-run with Mesa's software renderer).
#include "core/error.h"
#include "render/embedded_shaders.h"
#include "render/gl_program.h"
#include "render/mesh_view.h"

#include <GLFW/glfw3.h>
#include <gtest/gtest.h>

using namespace morphotex;
using render::GlProgram;

namespace {

class GlContext : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    ASSERT_TRUE(glfwInit()) << "no display: run under xvfb-run";
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    window_ = glfwCreateWindow(64, 64, "gl_program_test", nullptr, nullptr);
    ASSERT_NE(window_, nullptr);
    glfwMakeContextCurrent(window_);
  }
  static void TearDownTestSuite() {
    if (window_) glfwDestroyWindow(window_);
    glfwTerminate();
  }
  static GLFWwindow* window_;
};
GLFWwindow* GlContext::window_ = nullptr;

const std::vector<GlProgram::Attribute> kMeshAttributes{
    {"a_position", 0}, {"a_normal", 1}, {"a_camera_row0", 2}, {"a_camera_row1", 3}};

std::string message_of(const std::function<void()>& make) {
  try {
    make();
  } catch (const GlError& e) {
    return e.what();
  }
  return {};
}

} // namespace

TEST_F(GlContext, TheMeshViewsProgramResolvesEveryNameItUses) {
  EXPECT_NO_THROW(render::MeshView view);
}

TEST_F(GlContext, AUniformTheShadersDoNotHaveIsRefusedAtLinkTime) {
  const std::string why = message_of([] {
    GlProgram p(render::shaders::mesh_vert, render::shaders::mesh_frag, {"u_model_view", "u_colour"}, kMeshAttributes);
  });
  EXPECT_NE(why.find("no uniform 'u_colour'"), std::string::npos) << why;
}

TEST_F(GlContext, AnUnusedUniformIsRefusedToo) {
  // Declared but never read: the compiler drops it, and setting it would do nothing.
  const std::string vs = "#version 330 core\nlayout(location = 0) in vec3 a_position;\nuniform float u_unused;\n"
                         "void main() { gl_Position = vec4(a_position, 1.0); }\n";
  const std::string fs = "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n";
  EXPECT_NE(message_of([&] { GlProgram p(vs, fs, {"u_unused"}, {{"a_position", 0}}); }).find("u_unused"),
            std::string::npos);
  EXPECT_NO_THROW(GlProgram(vs, fs, {}, {{"a_position", 0}}));
}

TEST_F(GlContext, AnAttributeAtAnotherLocationIsRefused) {
  const std::string why = message_of([] {
    GlProgram p(render::shaders::mesh_vert, render::shaders::mesh_frag, {}, {{"a_normal", 0}});
  });
  EXPECT_NE(why.find("'a_normal' is at location 1, expected 0"), std::string::npos) << why;
}

TEST_F(GlContext, SettingANameNotResolvedIsABugThatThrows) {
  GlProgram p(render::shaders::mesh_vert, render::shaders::mesh_frag, {"u_mode"}, kMeshAttributes);
  p.use();
  EXPECT_NO_THROW(p.set("u_mode", 1));
  EXPECT_NE(message_of([&] { p.set("u_projection", glm::mat4(1.0f)); }).find("u_projection"), std::string::npos);
}

TEST_F(GlContext, AShaderThatDoesNotCompileGivesTheDriversLog) {
  const std::string why = message_of([] { GlProgram p("#version 330 core\nvoid main() { oops; }\n", "", {}, {}); });
  EXPECT_NE(why.find("does not compile"), std::string::npos) << why;
}
