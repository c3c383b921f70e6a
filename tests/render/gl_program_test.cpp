// Shader programs in a real OpenGL 3.3 core context (a hidden GLFW window;
// ctest runs this under xvfb-run with Mesa's software renderer).
#include "core/draw_arrays.h"
#include "core/error.h"
#include "render/embedded_shaders.h"
#include "render/gl_program.h"
#include "core/nearest_pixel.h"
#include "render/mesh_view.h"
#include "render/offscreen.h"

#include <GLFW/glfw3.h>
#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include <array>
#include <functional>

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

namespace {

/// A unit square facing the viewer, two triangles, each vertex's camera
/// mapping (x, y) in [0, 1]² onto a width x height photo.
void draw_square(render::MeshView& view, int width, int height, const render::DrawOptions& options,
                 render::OffscreenTarget& target) {
  Eigen::MatrixXd V(4, 3), N(4, 3), cameras = Eigen::MatrixXd::Zero(4, 8);
  V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  N.setZero();
  N.col(2).setOnes();
  for (int i = 0; i < 4; ++i) {
    cameras(i, 0) = width;        // pixel x = width * x
    cameras(i, 5) = -height;      // pixel y = height * (1 - y): the photo's rows top first
    cameras(i, 7) = height;
  }
  Eigen::MatrixXi F(2, 3);
  F << 0, 1, 2, 0, 2, 3;
  view.set_faces(F);
  const core::DrawArrays arrays = core::DrawArrays::make(V, N, cameras, {1, 1}, {0.0f, 0.0f}, nullptr);
  view.set_shape(arrays.positions, arrays.normals, arrays.cameras, arrays.textured, arrays.stretch);
  target.bind();
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  const glm::mat4 mv(1.0f);
  const glm::mat4 proj = glm::ortho(0.0f, 1.0f, 0.0f, 1.0f, -1.0f, 1.0f);
  view.draw(mv, proj, options);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

} // namespace

// A textured face that straddles the photo subject's outline takes the photo
// only inside it: past the outline its fragments are the untextured grey,
// not the background colour the photo was filled with.
TEST_F(GlContext, TheTexturedRegionEndsAtTheSubjectsOutlineWithinAFace) {
  const int w = 32, h = 16;
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(w) * h * 4);
  std::vector<std::uint8_t> inside(static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &rgba[4 * (std::size_t(y) * w + x)];
      const bool subject = x < w / 2; // the left half; the right half is background filled with red
      p[0] = subject ? 20 : 230, p[1] = subject ? 220 : 20, p[2] = 20, p[3] = subject ? 255 : 0;
      inside[std::size_t(y) * w + x] = subject;
    }
  render::MeshView view;
  view.set_photo(w, h, rgba);
  render::OffscreenTarget target(64, 32);
  render::DrawOptions options;
  const auto colour_at = [&](int x) { // the middle row of the picture
    const std::vector<std::uint8_t> shot = target.read_rgba();
    const std::uint8_t* p = &shot[4 * (std::size_t(16) * 64 + x)];
    return std::array<int, 3>{p[0], p[1], p[2]};
  };
  // Without the subject's distances: the whole face takes the photo, red included.
  draw_square(view, w, h, options, target);
  auto right = colour_at(56);
  EXPECT_GT(right[0], right[1] + 100) << "the filled background shows";
  view.set_subject_distance(w, h, core::nearest_inside_pixels(inside, w, h).distance);
  draw_square(view, w, h, options, target);
  const auto left = colour_at(8);
  right = colour_at(56);
  EXPECT_GT(left[1], left[0] + 100) << "the subject (green) where it is";
  EXPECT_LT(std::abs(right[0] - right[1]), 12) << "grey past the outline, not red: " << right[0] << " " << right[1];
  EXPECT_LT(std::abs(right[1] - right[2]), 16);
  options.fragment_outline = false; // the per-face rule, as exports have it
  draw_square(view, w, h, options, target);
  right = colour_at(56);
  EXPECT_GT(right[0], right[1] + 100);
}

// A snapshot's arrays reach the GPU only when they are new: the arrays the
// view already holds are skipped, and a partial upload draws what it says
// (the cameras alone sent: the picture moves with them, the shape stays).
TEST_F(GlContext, OnlyTheArraysThatChangedAreUploaded) {
  const int w = 32, h = 16;
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(w) * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &rgba[4 * (std::size_t(y) * w + x)];
      const bool left = x < w / 2;
      p[0] = left ? 230 : 20, p[1] = left ? 20 : 220, p[2] = 20, p[3] = 255;
    }
  render::MeshView view;
  view.set_photo(w, h, rgba);
  render::OffscreenTarget target(64, 32);
  Eigen::MatrixXd V(4, 3), N = Eigen::MatrixXd::Zero(4, 3), cameras = Eigen::MatrixXd::Zero(4, 8);
  V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  N.col(2).setOnes();
  for (int i = 0; i < 4; ++i) cameras(i, 0) = w, cameras(i, 5) = -h, cameras(i, 7) = h;
  Eigen::MatrixXi F(2, 3);
  F << 0, 1, 2, 0, 2, 3;
  view.set_faces(F);
  core::DrawArrays first = core::DrawArrays::make(V, N, cameras, {1, 1}, {0.0f, 0.0f}, nullptr);
  const auto send = [&](const core::DrawArrays& a) {
    view.set_shape(a.positions, a.normals, a.cameras, a.textured, a.stretch);
  };
  const auto draw_and_read_left = [&] {
    target.bind();
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    view.draw(glm::mat4(1.0f), glm::ortho(0.0f, 1.0f, 0.0f, 1.0f, -1.0f, 1.0f), render::DrawOptions{});
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    const std::vector<std::uint8_t> shot = target.read_rgba();
    const std::uint8_t* p = &shot[4 * (std::size_t(16) * 64 + 8)];
    return std::array<int, 3>{p[0], p[1], p[2]};
  };
  send(first);
  EXPECT_EQ(view.last_uploads().arrays, 5);
  EXPECT_EQ(view.last_uploads().bytes, (12 + 12 + 32 + 2) * sizeof(float) + 2); // positions, normals, cameras, stretch; 2 flag bytes
  auto left = draw_and_read_left();
  EXPECT_GT(left[0], left[1] + 100) << "the photo's left half (red) on the square's left";

  send(first);
  EXPECT_EQ(view.last_uploads().arrays, 0) << "nothing new, nothing sent";
  EXPECT_EQ(view.last_uploads().bytes, 0u);

  // New cameras that shift the photo by half its width; the rest shared.
  Eigen::MatrixXd shifted = cameras;
  shifted.col(3).setConstant(w / 2.0);
  const core::DrawArrays second = core::DrawArrays::make(V, N, shifted, {1, 1}, {0.0f, 0.0f}, &first);
  EXPECT_EQ(second.positions, first.positions);
  EXPECT_EQ(second.textured, first.textured);
  EXPECT_NE(second.cameras, first.cameras);
  send(second);
  EXPECT_EQ(view.last_uploads().arrays, 1);
  EXPECT_EQ(view.last_uploads().bytes, 32 * sizeof(float));
  left = draw_and_read_left();
  EXPECT_GT(left[1], left[0] + 100) << "the square's left now shows the photo's right half (green)";
}

#include "core/operators.h"
#include "core/shapes.h"
#include "core/visibility.h"

#include <cmath>
#include <numbers>

namespace {

/// A coarse sphere under a photo that looks at it along -z (every vertex's
/// camera the global one), seen from the side (+x): where the photo stops
/// seeing the sphere, textured (red) meets untextured (grey). Half of it (y >
/// 0) may be hidden from the photo by a square in front of it, edge-on from
/// the side. Returns, per picture row, the column of the rightmost red pixel
/// (-1 for none), and the column the grazing angle puts it at.
struct SideView {
  std::vector<int> edge;
  double expected_column = 0;
  int size = 0;
};

SideView draw_sphere_from_the_side(bool fragment_edges, bool hide_upper_half) {
  core::Mesh mesh = core::icosphere(2);
  if (hide_upper_half) {
    const auto n = mesh.V.rows();
    mesh.V.conservativeResize(n + 4, 3);
    mesh.V.bottomRows(4) << -1.5, 0.0, 4.0, 1.5, 0.0, 4.0, 1.5, 1.5, 4.0, -1.5, 1.5, 4.0; // beyond the depth tolerance
    mesh.F.conservativeResize(mesh.F.rows() + 2, 3);
    mesh.F.bottomRows(2) << n, n + 1, n + 2, n, n + 2, n + 3;
  }
  const int photo = 64;
  core::AffineCamera camera;
  camera.M << 20, 0, 0, 0, -20, 0; // 20 pixels per unit, looking along -z
  camera.c << photo / 2.0, photo / 2.0;
  Eigen::MatrixXd cameras(mesh.V.rows(), 8), uv(mesh.V.rows(), 2);
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
    cameras.row(v) = camera.packed();
    uv.row(v) = camera.project(mesh.V.row(v).transpose()).transpose();
  }
  const Eigen::MatrixXd N = core::vertex_normals(mesh.V, mesh.F);
  const core::VisibilitySettings settings;
  std::vector<std::uint8_t> textured =
      core::textured_faces(mesh.V, mesh.F, cameras, uv, camera, photo, photo, settings);
  std::vector<std::uint8_t> free(textured.size());
  for (std::size_t f = 0; f < free.size(); ++f) free[f] = !textured[f];
  if (fragment_edges) textured = core::fragment_edge_flags(mesh.F, textured, free);

  render::MeshView view;
  std::vector<std::uint8_t> red(static_cast<std::size_t>(photo) * photo * 4, 0);
  for (std::size_t p = 0; p < red.size(); p += 4) red[p] = 255, red[p + 3] = 255;
  view.set_photo(photo, photo, red);
  view.set_faces(mesh.F);
  const core::DrawArrays arrays =
      core::DrawArrays::make(mesh.V, N, cameras, textured, std::vector<float>(textured.size(), 0.0f), nullptr);
  view.set_shape(arrays.positions, arrays.normals, arrays.cameras, arrays.textured, arrays.stretch);
  std::array<float, 8> rows{};
  for (int c = 0; c < 8; ++c) rows[static_cast<std::size_t>(c)] = static_cast<float>(camera.packed()(c));
  const double grazing = settings.grazing_angle_degrees * std::numbers::pi / 180.0;
  view.set_photo_camera(0, rows, photo, photo, static_cast<float>(std::cos(grazing)),
                        static_cast<float>(core::depth_tolerance(settings, core::mean_edge_length(mesh.V, mesh.F),
                                                                 camera.scale())));

  SideView out;
  out.size = 256;
  render::OffscreenTarget target(out.size, out.size);
  target.bind();
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  // From +x: the picture's x runs along -z, its y along +y.
  const glm::mat4 mv = glm::lookAt(glm::vec3(3, 0, 0), glm::vec3(0, 0, 0), glm::vec3(0, 1, 0));
  const glm::mat4 proj = glm::ortho(-1.2f, 1.2f, -1.2f, 1.2f, 0.1f, 10.0f);
  render::DrawOptions options;
  options.fragment_edges = fragment_edges;
  options.fill = false;
  view.draw(mv, proj, options);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  const std::vector<std::uint8_t> shot = target.read_rgba(); // rows top first
  out.edge.assign(static_cast<std::size_t>(out.size), -1);
  for (int y = 0; y < out.size; ++y)
    for (int x = 0; x < out.size; ++x) {
      const std::uint8_t* p = &shot[4 * (static_cast<std::size_t>(y) * out.size + x)];
      if (p[0] > p[1] + 60) out.edge[static_cast<std::size_t>(y)] = x;
    }
  // The photo sees the sphere up to z = cos(grazing angle), at picture x = (1.2 - z) / 2.4 * size.
  out.expected_column = (1.2 - std::cos(grazing)) / 2.4 * out.size;
  return out;
}

/// The row of picture y for a height on the sphere.
int row_of(double height, int size) { return static_cast<int>((1.2 - height) / 2.4 * size); }

} // namespace

// Per fragment, the textured region ends where the photo stops seeing the
// surface: on a coarse sphere its edge, seen from the side, is the straight
// line the grazing angle draws, not the faces' staircase.
TEST_F(GlContext, TheTexturedRegionEndsPerFragmentWhereThePhotoStopsSeeing) {
  const auto spread = [](const SideView& view) {
    double worst = 0;
    int rows = 0;
    for (int y = row_of(0.7, view.size); y <= row_of(-0.7, view.size); ++y) {
      if (view.edge[static_cast<std::size_t>(y)] < 0) continue;
      ++rows;
      worst = std::max(worst, std::abs(view.edge[static_cast<std::size_t>(y)] - view.expected_column));
    }
    return std::pair(worst, rows);
  };
  const auto [per_face, face_rows] = spread(draw_sphere_from_the_side(false, false));
  const auto [per_fragment, fragment_rows] = spread(draw_sphere_from_the_side(true, false));
  EXPECT_GT(face_rows, 100);
  EXPECT_GT(fragment_rows, 100);
  std::printf("edge off the grazing line: per face %.1f px, per fragment %.1f px\n", per_face, per_fragment);
  EXPECT_GT(per_face, 8.0) << "the faces' staircase";
  EXPECT_LT(per_fragment, 3.0) << "a straight edge, to the interpolated normals' error";
}

// The photo's depth map: where something nearer hides the surface from the
// photo, a fragment beside a textured face does not take the photo.
TEST_F(GlContext, AFragmentThePhotoDoesNotSeeStaysUntextured) {
  const SideView view = draw_sphere_from_the_side(true, true);
  int red_above = 0, red_below = 0;
  for (int y = row_of(0.7, view.size); y <= row_of(0.05, view.size); ++y) red_above += view.edge[static_cast<std::size_t>(y)] >= 0;
  for (int y = row_of(-0.05, view.size); y <= row_of(-0.7, view.size); ++y) red_below += view.edge[static_cast<std::size_t>(y)] >= 0;
  EXPECT_EQ(red_above, 0) << "the half behind the square";
  EXPECT_GT(red_below, 60) << "the half the photo sees";
}
