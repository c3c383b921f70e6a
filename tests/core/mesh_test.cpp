#include "core/error.h"
#include "core/mesh.h"
#include "core/operators.h"
#include "core/shapes.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <string>

using namespace morphotex;
using namespace morphotex::core;

namespace {

double signed_volume(const Mesh& m) {
  double volume = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    volume += Eigen::Vector3d(m.V.row(m.F(f, 0))).dot(Eigen::Vector3d(m.V.row(m.F(f, 1))).cross(Eigen::Vector3d(m.V.row(m.F(f, 2))))) / 6.0;
  return volume;
}

std::string error_of(const Mesh& m) {
  try {
    check_manifold(m, "test.off");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

Mesh two_triangles() {
  Mesh m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 2, 1, 3;
  return m;
}

} // namespace

TEST(Shapes, CapsuleIsClosedOutwardManifold) {
  const Mesh c = capsule(1.0, 0.25, 32, 20);
  EXPECT_EQ(error_of(c), "");
  // Euler characteristic of a sphere: V - E + F = 2.
  EXPECT_EQ(c.vertex_count() - unique_edges(c.F).rows() + c.face_count(), 2);
  const double pi = 3.14159265358979;
  const double exact = pi * 0.25 * 0.25 * 2.0 + 4.0 / 3.0 * pi * 0.25 * 0.25 * 0.25;
  EXPECT_NEAR(signed_volume(c), exact, 0.03 * exact); // positive: normals point outward
}

TEST(Shapes, ClosedCylinderIsClosedOutwardUpright) {
  const Mesh c = closed_cylinder(0.5, 1.2, 48, 20, 6);
  EXPECT_EQ(error_of(c), "");
  EXPECT_EQ(c.vertex_count() - unique_edges(c.F).rows() + c.face_count(), 2);
  EXPECT_NEAR(c.V.col(1).minCoeff(), 0.0, 1e-12);
  EXPECT_NEAR(c.V.col(1).maxCoeff(), 1.2, 1e-12);
  const double pi = 3.14159265358979;
  const double exact = pi * 0.5 * 0.5 * 1.2;
  EXPECT_NEAR(signed_volume(c), exact, 0.01 * exact); // a 48-gon prism, normals outward
}

TEST(Shapes, LoopSubdivisionQuadruplesFaces) {
  const Mesh s = icosphere(1);
  const Mesh t = loop_subdivide(s);
  EXPECT_EQ(t.face_count(), 4 * s.face_count());
  EXPECT_EQ(t.vertex_count(), s.vertex_count() + unique_edges(s.F).rows());
  EXPECT_EQ(error_of(t), "");
}

TEST(CheckManifold, AcceptsGoodMesh) { EXPECT_EQ(error_of(two_triangles()), ""); }

TEST(CheckManifold, NamesEdgeSharedByThreeFaces) {
  Mesh m = two_triangles();
  m.V.conservativeResize(5, 3);
  m.V.row(4) << 0.5, 0.5, 1;
  m.F.conservativeResize(3, 3);
  m.F.row(2) << 1, 2, 4;
  EXPECT_NE(error_of(m).find("non-manifold edge (1, 2)"), std::string::npos) << error_of(m);
}

TEST(CheckManifold, NamesBowtieVertex) {
  Mesh m;
  m.V.resize(5, 3);
  m.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0, -1, -1, 0;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 0, 3, 4;
  EXPECT_NE(error_of(m).find("non-manifold vertex 0"), std::string::npos) << error_of(m);
}

TEST(CheckManifold, NamesFlippedNeighbour) {
  Mesh m = two_triangles();
  m.F.row(1) << 1, 2, 3;
  EXPECT_NE(error_of(m).find("opposite orientations"), std::string::npos) << error_of(m);
}

TEST(CheckManifold, NamesFaceWithBadIndexAndEmptyMesh) {
  Mesh m = two_triangles();
  m.F(1, 2) = 9;
  EXPECT_NE(error_of(m).find("face 1 refers to vertex 9"), std::string::npos) << error_of(m);
  EXPECT_NE(error_of(Mesh{}).find("empty"), std::string::npos);
  Mesh nan = two_triangles();
  nan.V(2, 1) = std::nan("");
  EXPECT_NE(error_of(nan).find("vertex 2 has a non-finite"), std::string::npos);
}

TEST(Operators, SliverFacesAreClampedNotRefused) {
  Mesh m = two_triangles();
  m.V.row(3) << 0.5, 0.5 + 1e-14, 0; // nearly on the shared edge: a needle
  int clamped = 0;
  const auto K = cotan_stiffness(m.V, m.F, &clamped);
  EXPECT_EQ(clamped, 1);
  EXPECT_TRUE(Eigen::MatrixXd(K).allFinite());
}

TEST(Operators, CotanLaplacianIsExactOnLinearFunctions) {
  const Mesh plane = grid_plane(8, 8, 1.0, 1.0);
  const auto K = cotan_stiffness(plane.V, plane.F);
  const Eigen::VectorXd f = plane.V.col(0) * 2.0 + plane.V.col(1);
  const Eigen::VectorXd Kf = K * f;
  for (int j = 1; j < 8; ++j)
    for (int i = 1; i < 8; ++i) EXPECT_NEAR(Kf(j * 9 + i), 0.0, 1e-12); // interior vertices
}

// The viewer's status bar once showed a raw "std::bad_alloc".
TEST(Errors, AFailedAllocationIsSaidInWords) {
  EXPECT_EQ(morphotex::describe(std::bad_alloc()), "not enough memory for this scene");
  EXPECT_EQ(morphotex::describe(morphotex::InputError("cow.off: line 3")), "cow.off: line 3");
}
