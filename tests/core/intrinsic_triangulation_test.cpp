#include "core/intrinsic_triangulation.h"
#include "core/operators.h"
#include "core/shapes.h"

#include "core/test_meshes.h"

#include <gtest/gtest.h>

#include <random>

using namespace morphotex::core;
using morphotex::testing::jittered_sphere;

namespace {

int negative_off_diagonals(const Eigen::SparseMatrix<double>& K) {
  int count = 0;
  for (int k = 0; k < K.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(K, k); it; ++it)
      if (it.row() != it.col() && it.value() > 1e-12) ++count; // stiffness: off-diagonals are -w
  return count;
}

} // namespace

TEST(IntrinsicTriangulation, EveryCotangentWeightIsNonNegativeAndTheAreaIsKept) {
  const Mesh m = jittered_sphere(3, 0.04, 5);
  ASSERT_GT(negative_off_diagonals(cotan_stiffness(m.V, m.F)), 20) << "the case must have negative weights";
  const IntrinsicTriangulation t = IntrinsicTriangulation::build(m.V, m.F, 0.0);
  EXPECT_GT(t.flips, 0);
  EXPECT_EQ(t.F.rows(), m.F.rows());
  EXPECT_EQ(negative_off_diagonals(t.cotan_stiffness(m.V.rows())), 0);
  EXPECT_NEAR(t.face_areas().sum(), face_areas(m.V, m.F).sum(), 1e-9);
  // The same surface: every vertex keeps its one-ring area sum's total.
  EXPECT_NEAR(t.vertex_areas(m.V.rows()).sum(), vertex_areas(m.V, m.F).sum(), 1e-9);
}

TEST(IntrinsicTriangulation, ADelaunayMeshIsLeftAsItIs) {
  const Mesh m = icosphere(2);
  const IntrinsicTriangulation t = IntrinsicTriangulation::build(m.V, m.F, 0.0);
  EXPECT_EQ(t.flips, 0);
  EXPECT_EQ(t.F, m.F);
}

TEST(IntrinsicTriangulation, ZeroAreaFacesAreMollifiedToPositiveArea) {
  Mesh m = icosphere(2);
  // A corner of face 0 onto the midpoint of its other two: no area left.
  m.V.row(m.F(0, 2)) = 0.5 * (m.V.row(m.F(0, 0)) + m.V.row(m.F(0, 1)));
  ASSERT_LT(face_areas(m.V, m.F).minCoeff(), 1e-15);
  const IntrinsicTriangulation t = IntrinsicTriangulation::build(m.V, m.F);
  EXPECT_GT(t.mollified, 0);
  EXPECT_GT(t.face_areas().minCoeff(), 0);
}
