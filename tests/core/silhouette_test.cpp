// The outline term: a bar whose photo shows one end bent, with features only
// on its middle. The features alone leave the end straight; the outline
// pulls it into the photo's silhouette.
#include "core/contour.h"
#include "core/operators.h"
#include "core/raster.h"
#include "core/shapes.h"
#include "core/solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

using namespace morphotex::core;

namespace {

constexpr int kWidth = 400, kHeight = 300;

AffineCamera photo_camera() {
  AffineCamera camera; // x right, y up, looking along -z
  camera.M << 120, 0, 0, 0, -120, 0;
  camera.c = Eigen::Vector2d(200, 150);
  return camera;
}

Eigen::MatrixXd project(const AffineCamera& camera, const Eigen::MatrixXd& V) {
  Eigen::MatrixXd P(V.rows(), 2);
  for (Eigen::Index i = 0; i < V.rows(); ++i) P.row(i) = camera.project(V.row(i).transpose()).transpose();
  return P;
}

/// A problem on `mesh` whose photo's subject is `subject` (0 / 1 per pixel), no features yet.
Problem problem_with_subject(const Mesh& mesh, const std::vector<std::uint8_t>& subject) {
  Problem p;
  p.mesh = mesh;
  p.image_width = kWidth;
  p.image_height = kHeight;
  p.alpha.resize(subject.size());
  for (std::size_t k = 0; k < subject.size(); ++k) p.alpha[k] = subject[k] ? 255 : 0;
  return p;
}

/// `count` features spread over the mesh's vertices v with keep(v), each at
/// its true pixel: where the camera sees it on the posed shape.
template <class Keep>
void add_true_features(Problem& p, const Eigen::MatrixXd& posed, const AffineCamera& camera, int count, Keep keep) {
  std::vector<int> candidates;
  for (Eigen::Index v = 0; v < p.mesh.V.rows(); ++v)
    if (keep(v)) candidates.push_back(static_cast<int>(v));
  for (int v : farthest_point_samples(p.mesh.V, candidates, count))
    p.features.push_back({SurfacePoint::at_vertex(v), camera.project(posed.row(v).transpose())});
}

struct BentEnd {
  Problem problem;
  std::vector<std::uint8_t> subject; // 0 / 1, the photo's silhouette
};

BentEnd bent_end_scene() {
  BentEnd scene;
  const Mesh bar = capsule(1.0, 0.25, 32, 24);
  const Eigen::MatrixXd posed = bend_about_z(bar.V, 0.7, 0.5, 0.1); // the right end turned by 40 degrees
  scene.subject = covered_pixels(bar.F, project(photo_camera(), posed), {}, kWidth, kHeight);
  scene.problem = problem_with_subject(bar, scene.subject);
  Problem& p = scene.problem;
  // Features on the middle only, where the pose did not move the bar.
  add_true_features(p, posed, photo_camera(), 8,
                    [&](Eigen::Index v) { return std::abs(bar.V(v, 0)) < 0.35 && bar.V(v, 2) > 0.1; });
  return scene;
}

/// Intersection over union of the result seen by its global camera and the photo's subject.
double iou(const BentEnd& scene, const Snapshot& snap) {
  const auto seen = covered_pixels(scene.problem.mesh.F, project(snap.global_camera, snap.V), {}, kWidth, kHeight);
  long both = 0, either = 0;
  for (std::size_t k = 0; k < seen.size(); ++k) {
    both += seen[k] && scene.subject[k];
    either += seen[k] || scene.subject[k];
  }
  return static_cast<double>(both) / static_cast<double>(either);
}

Snapshot solve(const Problem& problem, const SolverParams& params) {
  Solver solver(problem, params);
  std::optional<Snapshot> last;
  while (!solver.converged() && solver.iteration() < params.iterations) last = solver.step();
  return *last;
}

} // namespace

TEST(Silhouette, TheOutlinePullsAPartWithoutFeaturesIntoThePhotosSilhouette) {
  const BentEnd scene = bent_end_scene();
  SolverParams params;
  params.iterations = 40;
  params.outline = 0;
  const Snapshot without = solve(scene.problem, params);
  params.outline = 1.0;
  const Snapshot with = solve(scene.problem, params);
  const double before = iou(scene, without), after = iou(scene, with);
  EXPECT_LT(before, 0.93) << "the features alone should leave the end straight";
  EXPECT_GT(after, 0.96) << "IoU " << before << " without the outline term, " << after << " with it";
  EXPECT_GT(with.outline_pairs, 20);
  EXPECT_GT(with.outline_term, 0.0);
  EXPECT_EQ(without.outline_pairs, 0);
  // The bent end's tip follows: the vertex farthest along +x lands where the pose put it.
  Eigen::Index tip = 0;
  scene.problem.mesh.V.col(0).maxCoeff(&tip);
  const Eigen::MatrixXd posed = bend_about_z(scene.problem.mesh.V, 0.7, 0.5, 0.1);
  const Eigen::Vector2d want = photo_camera().project(posed.row(tip).transpose());
  const double error_with = (with.global_camera.project(with.V.row(tip).transpose()) - want).norm();
  const double error_without = (without.global_camera.project(without.V.row(tip).transpose()) - want).norm();
  EXPECT_LT(error_with, 0.35 * error_without) << error_with << " px with, " << error_without << " px without";
  std::printf("IoU %.3f -> %.3f with the outline; tip %.1f -> %.1f px; %d pairs\n", before, after, error_without,
              error_with, with.outline_pairs);
}

TEST(Silhouette, IsOnByDefaultWithAnAlphaChannelAndOffWithout) {
  BentEnd scene = bent_end_scene();
  SolverParams params;
  params.iterations = 2;
  EXPECT_GT(solve(scene.problem, params).outline_pairs, 20);
  params.outline = 0;
  EXPECT_EQ(solve(scene.problem, params).outline_pairs, 0);
  params.outline = 1.0;
  scene.problem.alpha.clear();
  EXPECT_EQ(solve(scene.problem, params).outline_pairs, 0);
  params.outline = -1;
  EXPECT_THROW(Solver(scene.problem, params), std::exception);
}

TEST(Silhouette, SilhouetteMaxPairsCapsThePairsOfAStep) {
  const BentEnd scene = bent_end_scene();
  SolverParams params;
  params.iterations = 2;
  const int all = solve(scene.problem, params).outline_pairs;
  ASSERT_GT(all, 12);
  params.outline_max_pairs = 12;
  EXPECT_EQ(solve(scene.problem, params).outline_pairs, 12);
  params.outline_max_pairs = 0;
  EXPECT_THROW(check_params(params), std::exception);
  params.outline_max_pairs = kMaxOutlinePairs + 1;
  EXPECT_THROW(check_params(params), std::exception);
}

// Fewer clicks: pairs suggested along the outline where the contour misses
// it (the bent end), taken as features, pull the end in without the term.
TEST(Silhouette, SuggestedOutlinePairsSitOnTheOutlineWhereTheContourMissesIt) {
  const BentEnd scene = bent_end_scene();
  const Problem& p = scene.problem;
  SolverParams params;
  params.iterations = 40;
  params.outline = 0; // the suggestions are for the user who leaves the term off
  const Snapshot features_only = solve(p, params);
  std::vector<Eigen::Vector2d> taken;
  for (const auto& f : p.features) taken.push_back(f.pixel);
  const double spacing = 15, reach = 60;
  const std::vector<OutlineSuggestion> suggested = suggest_outline_pairs(
      p.mesh.F, features_only.V, features_only.global_camera, p.alpha, kWidth, kHeight, taken, 8, 2.0, reach, spacing);
  ASSERT_GE(suggested.size(), 3u);
  ASSERT_LE(suggested.size(), 8u);
  const std::vector<int> contour = visible_contour_vertices(p.mesh.F, edge_faces(p.mesh.F), features_only.V,
                                                            features_only.global_camera, kWidth, kHeight);
  const auto subject = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < kWidth && y < kHeight && scene.subject[static_cast<std::size_t>(y) * kWidth + x];
  };
  for (std::size_t k = 0; k < suggested.size(); ++k) {
    const OutlineSuggestion& s = suggested[k];
    EXPECT_NE(std::find(contour.begin(), contour.end(), s.vertex), contour.end()) << "not a visible contour vertex";
    const int x = static_cast<int>(s.pixel.x()), y = static_cast<int>(s.pixel.y());
    EXPECT_TRUE(subject(x, y) && !(subject(x - 1, y) && subject(x + 1, y) && subject(x, y - 1) && subject(x, y + 1)))
        << "suggestion " << k << " at (" << x << ", " << y << ") is not on the subject's outline";
    const double gap = (features_only.global_camera.project(features_only.V.row(s.vertex).transpose()) - s.pixel).norm();
    EXPECT_NEAR(gap, s.gap, 1e-9);
    EXPECT_GT(gap, 2.0);
    EXPECT_LE(gap, reach);
    EXPECT_GT(p.mesh.V(s.vertex, 0), 0.3) << "the middle and the left end already match";
    for (const auto& t : taken) EXPECT_GE((t - s.pixel).norm(), spacing);
    for (std::size_t j = 0; j < k; ++j) EXPECT_GE((suggested[j].pixel - s.pixel).norm(), spacing);
    if (k > 0) {
      EXPECT_LE(s.gap, suggested[k - 1].gap) << "widest gaps first";
    }
  }
  // Taken as features, they bring the bent end into the silhouette.
  Problem more = p;
  for (const auto& s : suggested) more.features.push_back({SurfacePoint::at_vertex(s.vertex), s.pixel});
  const double before = iou(scene, features_only), after = iou(scene, solve(more, params));
  EXPECT_GT(after, before + 0.02) << "IoU " << before << " with the features alone, " << after << " with the suggestions";
  std::printf("%zu suggestions: IoU %.3f -> %.3f\n", suggested.size(), before, after);
}

// A pair joins a rim to an outline that faces the same way: across a gap,
// the nearest outline can be another part's, facing back at the rim. Here
// the photo's subject is the bar made thinner (|y| < 0.15) and, above a gap,
// a second band (0.33 < y < 0.6) whose lower edge is nearer the bar's upper
// rim (y = 0.25) than the bar's own outline is. That edge faces down, the
// rim up: no pair, and the bar does not grow into the gap.
TEST(Silhouette, ARimIsNeverPulledOntoAnOutlineFacingTheOtherWay) {
  const Mesh bar = capsule(1.0, 0.25, 32, 24);
  Problem problem;
  problem.mesh = bar;
  problem.image_width = kWidth;
  problem.image_height = kHeight;
  const AffineCamera camera = photo_camera();
  problem.alpha.assign(static_cast<std::size_t>(kWidth) * kHeight, 0);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const double wx = (x + 0.5 - camera.c.x()) / 120.0, wy = (camera.c.y() - (y + 0.5)) / 120.0;
      const bool thin_bar = std::abs(wy) < 0.15 && std::abs(wx) < 1.2;
      const bool band_above = wy > 0.33 && wy < 0.6 && std::abs(wx) < 1.2;
      if (thin_bar || band_above) problem.alpha[static_cast<std::size_t>(y) * kWidth + x] = 255;
    }
  // Features on the front, near the middle line, where the pose is the rest pose.
  add_true_features(problem, bar.V, camera, 8,
                    [&](Eigen::Index v) { return bar.V(v, 2) > 0.2 && std::abs(bar.V(v, 1)) < 0.1; });
  SolverParams params;
  params.iterations = 30;
  params.outline = 1.0;
  const Snapshot result = solve(problem, params);
  EXPECT_GT(result.outline_pairs, 10) << "the lower rim still has its pairs";
  double top = -1e9, bottom = 1e9; // of the result seen by its camera, in the bar's units
  for (Eigen::Index v = 0; v < result.V.rows(); ++v) {
    const double y = (camera.c.y() - result.global_camera.project(result.V.row(v).transpose()).y()) / 120.0;
    top = std::max(top, y), bottom = std::min(bottom, y);
  }
  EXPECT_LT(top, 0.27) << "the upper rim was pulled up into the gap";
  EXPECT_GT(bottom, -0.22) << "the lower rim follows the bar's own outline up";
  std::printf("rims at %.3f and %.3f (rest: +-0.25; the thin bar's outline +-0.15, the band's 0.33)\n", top, bottom);
}

// A bar the photo shows 30 % shorter, features only on its middle (where the
// shortening moves little): the features leave its ends where they were, the
// outline pulls them in (the scale freedom of asap lets the bar shorten).
TEST(Silhouette, TheOutlineRecoversTheLengthOfABarThePhotoShowsShorter) {
  const Mesh bar = capsule(1.0, 0.25, 32, 24);
  Eigen::MatrixXd posed = bar.V;
  posed.col(0) *= 0.7;
  const AffineCamera camera = photo_camera();
  const std::vector<std::uint8_t> subject = covered_pixels(bar.F, project(camera, posed), {}, kWidth, kHeight);
  Problem problem = problem_with_subject(bar, subject);
  add_true_features(problem, posed, camera, 8,
                    [&](Eigen::Index v) { return std::abs(bar.V(v, 0)) < 0.3 && bar.V(v, 2) > 0.1; });
  const auto seen_length = [&](const Snapshot& s) { // in the photo, in the bar's units
    double lo = 1e9, hi = -1e9;
    for (Eigen::Index v = 0; v < s.V.rows(); ++v) {
      const double x = s.global_camera.project(s.V.row(v).transpose()).x();
      lo = std::min(lo, x), hi = std::max(hi, x);
    }
    return (hi - lo) / 120.0;
  };
  const double truth = 0.7 * 2.5; // the capsule's length, caps included, shortened
  SolverParams params;
  params.iterations = 40;
  params.outline = 0;
  const Snapshot without = solve(problem, params);
  params.outline = 1.0;
  const Snapshot with = solve(problem, params);
  BentEnd scene{problem, subject};
  const double length_without = seen_length(without), length_with = seen_length(with);
  EXPECT_GT(std::abs(length_without - truth), 0.15 * truth) << "the features alone should not shorten it";
  EXPECT_LT(std::abs(length_with - truth), 0.05 * truth) << length_with << " against " << truth;
  // Not all of the subject: asap's one scale per vertex also thins the bar a little (0.94 measured).
  EXPECT_GT(iou(scene, with), 0.92);
  EXPECT_GT(iou(scene, with), iou(scene, without) + 0.1);
  std::printf("length %.3f -> %.3f (truth %.3f); IoU %.3f -> %.3f\n", length_without, length_with, truth,
              iou(scene, without), iou(scene, with));
}

// Only the mesh's outline meets the photo's: a contour inside it (a leg in
// front of the body) has no counterpart there. Here a thin bar lies in
// front of a wider one, its upper rim 0.1 below the body's upper outline,
// and the photo is the mesh's own projection: nothing should move. Pulled
// to the nearest outline that faces its way, the thin bar's upper rim went
// up to the body's edge.
TEST(Silhouette, AContourInsideTheMeshsOwnOutlineIsNotPulled) {
  const Mesh body = capsule(1.0, 0.4, 32, 24), leg = capsule(0.5, 0.1, 24, 12);
  Mesh mesh;
  mesh.V.resize(body.V.rows() + leg.V.rows(), 3);
  mesh.F.resize(body.F.rows() + leg.F.rows(), 3);
  mesh.V << body.V, leg.V.rowwise() + Eigen::RowVector3d(0, 0.2, 0.6);
  mesh.F << body.F, leg.F.array() + static_cast<int>(body.V.rows());
  const AffineCamera camera = photo_camera();
  Problem problem = problem_with_subject(mesh, covered_pixels(mesh.F, project(camera, mesh.V), {}, kWidth, kHeight));
  const Eigen::Index body_end = body.V.rows();
  add_true_features(problem, mesh.V, camera, 6, [&](Eigen::Index v) { return v < body_end && mesh.V(v, 2) > 0.2; });
  add_true_features(problem, mesh.V, camera, 6, [&](Eigen::Index v) { return v >= body_end && mesh.V(v, 2) > 0.2; });
  SolverParams params;
  params.iterations = 20;
  params.outline = 1.0;
  const Snapshot result = solve(problem, params);
  EXPECT_GT(result.outline_pairs, 10) << "the body's outline has its pairs";
  double leg_top = -1e9; // the thin bar's upper rim seen by the camera, in the bar's units (rest: 0.3)
  for (Eigen::Index v = body.V.rows(); v < mesh.V.rows(); ++v)
    leg_top = std::max(leg_top, (camera.c.y() - result.global_camera.project(result.V.row(v).transpose()).y()) / 120.0);
  EXPECT_LT(std::abs(leg_top - 0.3), 0.02) << "the thin bar's rim was pulled towards the body's outline";
  std::printf("the thin bar's upper rim at %.3f (rest 0.3, the body's outline 0.4)\n", leg_top);
}

// The photo's frame is not the subject's outline: a photo whose alpha is
// opaque everywhere (many tools save one) has no outline to pull to, and a
// bar that ends 10 px from the frame is not stretched onto it.
TEST(Silhouette, AnOpaquePhotoHasNoOutlineAtItsFrame) {
  const Mesh bar = capsule(1.0, 0.25, 32, 24);
  AffineCamera camera = photo_camera();
  camera.c.x() = kWidth - 10 - 1.25 * 120; // the bar's right end 10 px from the frame
  Problem problem;
  problem.mesh = bar;
  problem.image_width = kWidth;
  problem.image_height = kHeight;
  problem.alpha.assign(static_cast<std::size_t>(kWidth) * kHeight, 255);
  add_true_features(problem, bar.V, camera, 8, [&](Eigen::Index v) { return bar.V(v, 2) > 0.1; });
  SolverParams params;
  params.iterations = 10;
  params.outline = 0;
  const Snapshot without = solve(problem, params);
  params.outline = 1;
  const Snapshot with = solve(problem, params);
  EXPECT_EQ(with.outline_pairs, 0) << "contour vertices were paired with the photo's frame";
  EXPECT_LT((with.V - without.V).cwiseAbs().maxCoeff(), 1e-9);
}

// A subject the mesh cannot match everywhere (the bar's photo with a saw-tooth
// outline and a bump). A shape shrunk by s under a camera grown by 1 / s
// meets the same pixels, and asap's detail energy shrinks with the shape: with
// outline pairs that are never all met, shape and camera slid that way step
// after step (the camera's scale from 123 to 143 in 60 steps, the features'
// misfit up 15 times) and the solve never converged. The global camera keeps
// its first scale while the term is on.
TEST(Silhouette, WithPairsThatCannotAllBeMetShapeAndCameraDoNotSlideApart) {
  BentEnd scene = bent_end_scene();
  Problem& p = scene.problem;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const std::size_t k = static_cast<std::size_t>(y) * kWidth + x;
      const bool tooth = (x / 6) % 2 == 0 && std::abs(y - 150) < 40;
      const bool bump = std::hypot(x - 170.0, y - 110.0) < 22;
      const bool inside = scene.subject[k] && !(tooth && !scene.subject[k + 4 * kWidth]);
      p.alpha[k] = inside || bump ? 255 : 0;
    }
  SolverParams params;
  params.iterations = 60;
  Solver solver(p, params);
  std::optional<Snapshot> first, last;
  while (!solver.converged() && solver.iteration() < params.iterations) {
    last = solver.step();
    if (!first) first = last;
  }
  EXPECT_TRUE(last->converged) << "after " << last->iteration << " iterations";
  EXPECT_GT(last->outline_pairs, 20);
  EXPECT_NEAR(last->global_camera.scale(), first->global_camera.scale(), 1e-6 * first->global_camera.scale());
  const double bar_length = (last->V.colwise().maxCoeff() - last->V.colwise().minCoeff())(0);
  EXPECT_GT(bar_length, 2.3) << "the bar (2.5 long) shrank";
  std::printf("converged after %d iterations; camera scale %.1f; bar length %.3f\n", last->iteration,
              last->global_camera.scale(), bar_length);
}

// Outline pairs known in advance (another tool's contour matching, a
// benchmark's ground truth) replace the term's own search: here the photo has
// no alpha at all, only the bent bar's outline vertices, each given the line
// through its true pixel.
TEST(Silhouette, KnownOutlinePairsPullWithoutAnAlphaChannel) {
  BentEnd scene = bent_end_scene();
  const Mesh& bar = scene.problem.mesh;
  const Eigen::MatrixXd posed = bend_about_z(bar.V, 0.7, 0.5, 0.1);
  const AffineCamera camera = photo_camera();
  const Eigen::MatrixXd normals = vertex_normals(posed, bar.F);
  Problem problem = scene.problem;
  problem.alpha.clear();
  for (int v : outline_contour_vertices(bar.F, edge_faces(bar.F), posed, normals, camera, kWidth, kHeight))
    problem.known_outline.push_back({v, camera.project(posed.row(v).transpose()),
                                     (camera.M * normals.row(v).transpose()).normalized()});
  ASSERT_GT(problem.known_outline.size(), 40u);
  SolverParams params;
  params.iterations = 40;
  const Snapshot with = solve(problem, params);
  EXPECT_EQ(with.outline_pairs, static_cast<int>(problem.known_outline.size()));
  params.outline = 0;
  const Snapshot without = solve(problem, params);
  EXPECT_EQ(without.outline_pairs, 0);
  EXPECT_LT(iou(scene, without), 0.93);
  EXPECT_GT(iou(scene, with), 0.96) << "IoU " << iou(scene, without) << " without the pairs";
  std::printf("%zu known pairs, no alpha: IoU %.3f -> %.3f\n", problem.known_outline.size(), iou(scene, without),
              iou(scene, with));

  // A new photo drops them: their pixels are the old photo's.
  params.outline = 1;
  Solver solver(problem, params);
  EXPECT_GT(solver.step()->outline_pairs, 40);
  std::vector<Feature> halved = problem.features;
  for (Feature& f : halved) f.pixel *= 0.5;
  solver.set_photo(kWidth / 2, kHeight / 2, {}, halved);
  EXPECT_TRUE(solver.problem().known_outline.empty());

  // A bad pair is named.
  Problem bad = problem;
  bad.known_outline[3].vertex = bar.vertex_count();
  try {
    Solver s(bad, params);
    ADD_FAILURE() << "a vertex out of range was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("outline pair 3: vertex"), std::string::npos) << e.what();
  }
  bad = problem;
  bad.known_outline[5].normal.setZero();
  EXPECT_THROW(Solver(bad, params), std::exception);
  bad = problem;
  bad.known_outline[0].pixel.x() = kWidth + 10;
  EXPECT_THROW(Solver(bad, params), std::exception);
}

// The photo's subject is another shape than the mesh (as every demo's is: a
// tiger for a lion): here a fatter bar, bent further than the features say.
// The outline may reshape the contour, but the features stay where the user
// put them: their error under the global camera at most 10 % above the
// features alone, while the IoU rises.
TEST(Silhouette, TheOutlineLeavesTheFeaturesOnTheirPixelsWhereTheSubjectDisagrees) {
  const Mesh bar = capsule(1.0, 0.25, 32, 24);
  const Mesh fat = capsule(1.0, 0.32, 32, 24);
  const Eigen::MatrixXd posed = bend_about_z(bar.V, 0.7, 0.5, 0.1);
  const std::vector<std::uint8_t> subject =
      covered_pixels(fat.F, project(photo_camera(), bend_about_z(fat.V, 0.9, 0.5, 0.1)), {}, kWidth, kHeight);
  BentEnd scene;
  scene.subject = subject;
  scene.problem = problem_with_subject(bar, subject);
  add_true_features(scene.problem, posed, photo_camera(), 12, [&](Eigen::Index v) { return bar.V(v, 2) > 0.1; });
  const auto mean_feature_error = [&](const Snapshot& snap) {
    double sum = 0;
    for (const Feature& f : scene.problem.features)
      sum += (snap.global_camera.project(f.point.position(snap.V)) - f.pixel).norm();
    return sum / static_cast<double>(scene.problem.features.size());
  };
  SolverParams params;
  params.iterations = 60;
  params.outline = 0;
  const Snapshot without = solve(scene.problem, params);
  params.outline = 1.0;
  const Snapshot with = solve(scene.problem, params);
  const double error_without = mean_feature_error(without), error_with = mean_feature_error(with);
  EXPECT_LE(error_with, 1.1 * error_without) << error_with << " px with the outline, " << error_without << " without";
  EXPECT_GT(iou(scene, with), iou(scene, without) + 0.02);
  std::printf("features %.2f -> %.2f px with the outline; IoU %.3f -> %.3f\n", error_without, error_with,
              iou(scene, without), iou(scene, with));
}
