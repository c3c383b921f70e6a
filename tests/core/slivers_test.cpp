// Meshes with sliver and zero-area faces, densified as a scanner's or CAD
// export's are: the deformation's system must stay positive definite, and
// where a system truly is not, the message names the vertex and its faces.
#include "core/deformation.h"
#include "core/error.h"
#include "core/linear_solver.h"
#include "core/mesh.h"
#include "core/operators.h"
#include "core/shape_frame.h"
#include "core/shapes.h"
#include "core/solver.h"

#include "test_meshes.h"

#include <gtest/gtest.h>

#include <optional>

#include <Eigen/Geometry>

#include <cmath>
#include <string>

using namespace morphotex;
using namespace morphotex::core;

namespace {

/// The capped sphere, midpoint-subdivided twice (866 vertices): the caps'
/// inner vertices have no area at all, their neighbours a sliver's.
Mesh densified_caps() {
  Mesh mesh = morphotex::testing::capped_sphere(1, 7);
  for (int k = 0; k < 2; ++k) mesh = midpoint_subdivide(mesh);
  return mesh;
}

/// 24 features spread over the front, their pixels where a smoothly
/// displaced copy projects: the deformation has work to do.
Problem problem_on(const Mesh& mesh) {
  Problem problem;
  problem.mesh = mesh;
  problem.image_width = problem.image_height = 512;
  AffineCamera cam;
  cam.M << 200, 0, 0, 0, -200, 0;
  cam.c = Eigen::Vector2d(256, 256);
  std::vector<int> front;
  const Eigen::MatrixXd N = vertex_normals(mesh.V, mesh.F);
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    if (N(v, 2) > 0.3) front.push_back(static_cast<int>(v));
  for (int v : farthest_point_samples(mesh.V, front, 24)) {
    const Eigen::Vector3d p = mesh.V.row(v).transpose();
    const Eigen::Vector3d moved = p + 0.05 * Eigen::Vector3d(std::sin(3 * p.y()), std::cos(2 * p.x()), 0);
    problem.features.push_back({SurfacePoint::at_vertex(v), cam.project(moved)});
  }
  return problem;
}

/// One deformation round of `mesh` with a pull of 0.05 on vertex 0.
struct Deformed {
  Eigen::MatrixXd V0, V;          ///< the normalised rest shape and the result
  Deformer::AnchorRaise raise;
};
Deformed deform_once(const Mesh& mesh, const DeformSettings& settings) {
  const ShapeFrame frame = ShapeFrame::build(mesh);
  const Deformer deformer(frame.V0, frame.operators, std::vector<std::uint8_t>(mesh.V.rows(), 1), settings);
  ConstraintSet photo;
  ProjectionConstraint pull;
  pull.point = SurfacePoint::at_vertex(0);
  pull.camera.M << 1, 0, 0, 0, 1, 0;
  pull.target = frame.V0.row(0).head<2>().transpose() + Eigen::Vector2d(0.05, 0);
  photo.add(pull);
  const Deformer::Result result = deformer.deform(frame.V0, {}, photo);
  EXPECT_TRUE(result.V.allFinite());
  return {frame.V0, result.V, deformer.anchor_raise()};
}

} // namespace

TEST(Slivers, MidpointSubdivisionKeepsTheSurfaceAndEveryFaceShape) {
  const Mesh coarse = morphotex::testing::capped_sphere(1, 7);
  const Mesh fine = midpoint_subdivide(coarse);
  EXPECT_EQ(fine.vertex_count(), coarse.vertex_count() + unique_edges(coarse.F).rows());
  EXPECT_EQ(fine.face_count(), 4 * coarse.face_count());
  EXPECT_NEAR(face_areas(fine.V, fine.F).sum(), face_areas(coarse.V, coarse.F).sum(), 1e-12);
  EXPECT_NO_THROW(check_manifold(fine, "fine"));
  // The corner face of each split is its parent halved: the same angles.
  for (Eigen::Index f = 0; f < coarse.F.rows(); f += 17) {
    const Eigen::Vector3d a = fine.V.row(fine.F(4 * f, 1)) - fine.V.row(fine.F(4 * f, 0));
    const Eigen::Vector3d b = coarse.V.row(coarse.F(f, 1)) - coarse.V.row(coarse.F(f, 0));
    EXPECT_NEAR(a.norm(), 0.5 * b.norm(), 1e-12);
  }
}

// A face of three collinear corners has a zero sine: its cotangents were set
// to +max_cot, which passed the clamping test, so that it was not counted and
// the curvature term took +1000 on all three of its edges.
TEST(Slivers, AFaceOfCollinearCornersCountsAsDegenerate) {
  const Mesh mesh = morphotex::testing::capped_sphere(1, 7);
  int degenerate = 0;
  (void)cotan_stiffness(mesh.V, mesh.F, &degenerate);
  const int caps = static_cast<int>(mesh.V.rows() - icosphere(1).V.rows());
  ASSERT_GT(caps, 4);
  EXPECT_EQ(degenerate, caps);

  // Left out, the caps' edges carry only their neighbours' true cotangents.
  const Eigen::SparseMatrix<double> skipped = cotan_stiffness(mesh.V, mesh.F, nullptr, 1e3, DegenerateFaces::Skip);
  EXPECT_LT(Eigen::MatrixXd(skipped).cwiseAbs().maxCoeff(), 20.0);
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(mesh.V.rows());
  EXPECT_LT((skipped * ones).cwiseAbs().maxCoeff(), 1e-9); // still a Laplacian
}

// Reproduces CGAL's man.off midpoint-subdivided to 280k vertices: "deformation:
// the system matrix is not positive definite". The bending term's rows grew as
// cot^2 / area at the caps, past what the anchor's weight could hold in rounding.
TEST(Slivers, ADensifiedMeshWithZeroAreaCapsDeforms) {
  const Mesh mesh = densified_caps();
  const ShapeFrame frame = ShapeFrame::build(mesh);
  ASSERT_GT(frame.operators.clamped_faces, 100);
  ASSERT_LT(frame.operators.mass.minCoeff(), 1e-9 * frame.operators.mass.mean());
  DeformSettings settings;
  settings.mode = DeformMode::Asap;
  for (const LinearSolverKind kind : {LinearSolverKind::Cholmod, LinearSolverKind::SimplicialLdlt}) {
    settings.linear_solver = kind;
    Deformed deformed;
    ASSERT_NO_THROW(deformed = deform_once(mesh, settings)) << to_string(kind);
    EXPECT_EQ(deformed.raise.factor, 1.0) << to_string(kind) << ": the caps' faces are left out, not outweighed";
    EXPECT_GT((deformed.V.row(0) - deformed.V0.row(0)).norm(), 0.01) << "the pull moved nothing";
  }

  // And the whole solve, to convergence, with its features on their pixels.
  SolverParams params;
  params.iterations = 30;
  Solver solver(problem_on(mesh), params);
  std::optional<Snapshot> last;
  while (!solver.converged() && solver.iteration() < params.iterations) ASSERT_NO_THROW(last = solver.step());
  ASSERT_TRUE(last);
  EXPECT_TRUE(last->V.allFinite());
  EXPECT_LT(last->photo_term, 1e-2);
}


// Needles of true but tiny area (cotangents near 900, areas 7e-4 of the mean),
// densified to 13k vertices: the curvature normals divide by those areas, the
// bending rows grow 1e4 times the others', and the factorisation's rounding
// outweighs the anchor: it stopped with "not positive definite". Now the
// anchor is raised, the solve goes on, and the warning says where and why.
TEST(Slivers, NeedlesThatOutweighTheAnchorRaiseItAndTheWarningSaysWhere) {
  Mesh mesh = morphotex::testing::capped_sphere(2, 7, 5.5e-4);
  for (int k = 0; k < 3; ++k) mesh = midpoint_subdivide(mesh);
  DeformSettings settings;
  settings.mode = DeformMode::Asap;
  // The raise depends on rounding (this BLAS, this CHOLMOD): on a machine whose
  // factorisation holds at raise 1 there is nothing to test but that it solves.
  Deformer::AnchorRaise raise;
  ASSERT_NO_THROW(raise = deform_once(mesh, settings).raise);
  if (raise.factor == 1.0) GTEST_SKIP() << "the factorisation held without a raise here";
  EXPECT_GE(raise.factor, 100.0);
  EXPECT_GE(raise.vertex, 0);

  Solver solver(problem_on(mesh), SolverParams{});
  std::optional<Snapshot> last;
  for (int k = 0; k < 3; ++k) ASSERT_NO_THROW(last = solver.step());
  std::string said;
  for (const std::string& w : solver.warnings()) said += w + "\n";
  EXPECT_NE(said.find("the deformation's system was not positive definite at vertex "), std::string::npos) << said;
  EXPECT_NE(said.find("(of faces "), std::string::npos) << said;
  EXPECT_NE(said.find("its anchor was raised 100-fold"), std::string::npos) << said;
  // The step's snapshot carries them too: the viewer's status bar shows them.
  ASSERT_TRUE(last);
  EXPECT_EQ(last->warnings, solver.warnings());
}

// A bending weight 1000 times the default on the same needles: raised further, still solved.
TEST(Slivers, AHugeBendingWeightOnNeedlesIsSolvedWithAStrongerAnchor) {
  Mesh mesh = morphotex::testing::capped_sphere(1, 7, 1e-3);
  for (int k = 0; k < 3; ++k) mesh = midpoint_subdivide(mesh);
  DeformSettings settings;
  settings.mode = DeformMode::Asap;
  settings.bending = 10;
  ASSERT_NO_THROW((void)deform_once(mesh, settings)); // the raise itself depends on rounding
}

TEST(Slivers, AMatrixThatIsNotPositiveDefiniteIsNamedByTheVertexWhereItBrokeDown) {
  // A 9 x 7 grid's Laplacian plus a mass, one vertex's diagonal made negative:
  // the fill-reducing orderings reorder a grid, so the failed pivot must be mapped back.
  const int nx = 9, ny = 7, n = nx * ny;
  for (const int bad : {0, 17, 31, 62}) {
    std::vector<Eigen::Triplet<double>> entries;
    for (int i = 0; i < n; ++i) entries.emplace_back(i, i, i == bad ? -1.0 : 4.5);
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const int i = y * nx + x;
        if (x + 1 < nx) entries.emplace_back(i + 1, i, -1.0);
        if (y + 1 < ny) entries.emplace_back(i + nx, i, -1.0);
      }
    Eigen::SparseMatrix<double> A(n, n);
    A.setFromTriplets(entries.begin(), entries.end());
    for (const LinearSolverKind kind : {LinearSolverKind::Cholmod, LinearSolverKind::SimplicialLdlt}) {
      auto solver = make_linear_solver(kind);
      try {
        solver->factor(A, false, "test system");
        ADD_FAILURE() << to_string(kind) << ": factored a matrix that is not positive definite";
      } catch (const NotPositiveDefinite& e) {
        EXPECT_EQ(e.row(), bad) << to_string(kind);
        EXPECT_NE(std::string(e.what()).find("test system: the system matrix is not positive definite at vertex " +
                                             std::to_string(bad)),
                  std::string::npos)
            << e.what();
      }
    }
  }
}

TEST(Slivers, AVertexIsDescribedByItsFacesAndTheirSmallestAngle) {
  Mesh mesh = morphotex::testing::capped_sphere(1, 7);
  const long cap_vertex = static_cast<long>(icosphere(1).V.rows()); // the first cap's middle vertex
  const std::string text = faces_around_vertex(mesh, cap_vertex);
  EXPECT_NE(text.find(" (of faces "), std::string::npos) << text;
  const std::size_t at = text.find("their smallest angle ");
  ASSERT_NE(at, std::string::npos) << text;
  EXPECT_LT(std::stod(text.substr(at + 21)), 1e-6) << text; // collinear corners, to rounding
  EXPECT_NE(text.find(" degrees)"), std::string::npos) << text;
  EXPECT_EQ(faces_around_vertex(mesh, -1), "");
}
