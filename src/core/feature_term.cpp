#include "core/feature_term.h"

#include "core/error.h"
#include "core/parallel.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

namespace morphotex::core {

namespace {

/// Camera weights and feature weights of the columns `columns` of the table.
void derive(CameraWeights& w, const std::vector<Eigen::Index>& columns, const std::vector<std::uint8_t>& covered,
            const PhotoParams& params, const ShapeFrame& frame) {
  const Eigen::MatrixXd& D = *w.table->D;
  const Eigen::Index rows = D.rows(), cols = static_cast<Eigen::Index>(columns.size());
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(rows);
  for (Eigen::Index j = 0; j < cols; ++j) // column by column: D is column-major
    sum += D.col(columns[j]).unaryExpr([](double d) { return std::isfinite(d) ? d : 1e3; });
  double best = std::numeric_limits<double>::infinity();
  w.nearest = 0;
  for (Eigen::Index i = 0; i < rows; ++i)
    if (covered[i] && sum(i) < best) {
      best = sum(i);
      w.nearest = i;
    }

  const double beta = params.beta, eps = params.epsilon;
  w.beta = w.epsilon = std::numeric_limits<double>::quiet_NaN(); // W is not valid for anything until done
  w.W.resize(rows, cols);
  const double* d = D.data();
  double* out = w.W.data();
  parallel_for(static_cast<std::size_t>(rows * cols), [&](std::size_t begin, std::size_t end) {
    auto j = static_cast<Eigen::Index>(begin) / rows, i = static_cast<Eigen::Index>(begin) % rows;
    for (std::size_t k = begin; k < end; ++k) {
      const double x = d[columns[j] * rows + i];
      // exp(beta log d): a fifth faster than pow; d = 0 gives 1 / epsilon, d = inf gives 0.
      const double power = beta == 2.0 ? x * x : std::exp(beta * std::log(x));
      out[k] = std::isfinite(x) ? 1.0 / (eps + power) : 0.0;
      if (++i == rows) i = 0, ++j;
    }
  }, 1 << 16);
  w.omega = w.W.transpose() * frame.mass_fraction;
  w.beta = beta;
  w.epsilon = eps;
}

/// The second principal spread of the rows of X over the first (0 for
/// fewer than two distinct rows): how far the points are from one line.
double second_spread(const Eigen::MatrixXd& X) {
  if (X.rows() < 2) return 0;
  const Eigen::MatrixXd centred = X.rowwise() - X.colwise().mean();
  // The covariance's eigenvalues are the squared spreads: O(rows), whatever the mesh's size.
  const Eigen::MatrixXd covariance = centred.transpose() * centred;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance, Eigen::EigenvaluesOnly);
  const Eigen::VectorXd lambda = eigen.eigenvalues().reverse(); // largest first
  return lambda(0) > 0 && lambda.size() > 1 ? std::sqrt(std::max(lambda(1), 0.0) / lambda(0)) : 0.0;
}

} // namespace

double deformation_share(double spread) {
  const double t = std::clamp((spread - kHeldSpread) / (kFreeSpread - kHeldSpread), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

void FeatureTerm::adopt(const ShapeFrame& frame, std::vector<Feature> features) {
  const auto P = features.size();
  const auto nv = static_cast<Eigen::Index>(frame.V0.rows());
  std::vector<SurfacePoint> new_points;
  Eigen::MatrixXd new_pixels(static_cast<Eigen::Index>(P), 2);
  for (std::size_t j = 0; j < P; ++j) {
    new_points.push_back(features[j].point);
    new_pixels.row(static_cast<Eigen::Index>(j)) = features[j].pixel.transpose();
  }
  std::vector<Eigen::Triplet<double>> sel;
  for (std::size_t j = 0; j < P; ++j)
    for (int k = 0; k < 3; ++k)
      if (new_points[j].bary(k) != 0) sel.emplace_back(j, new_points[j].vertices(k), new_points[j].bary(k));
  Eigen::SparseMatrix<double> new_selection(static_cast<Eigen::Index>(P), nv);
  new_selection.setFromTriplets(sel.begin(), sel.end());
  AffineCamera new_prior =
      fit_affine_camera(new_selection * frame.V0, new_pixels, Eigen::VectorXd::Ones(static_cast<Eigen::Index>(P)));
  if (!(new_prior.scale() > 0)) throw InputError("the features do not determine a camera (degenerate configuration)");

  const Components& components = frame.components;
  std::vector<std::uint8_t> has_feature(components.count, 0);
  for (const auto& p : new_points) has_feature[components.vertex_component[p.vertices(0)]] = 1;
  std::vector<std::uint8_t> now(static_cast<std::size_t>(nv));
  for (Eigen::Index v = 0; v < nv; ++v) now[v] = has_feature[components.vertex_component[v]];
  // Count only components with faces (isolated vertices are not worth a warning).
  std::vector<std::uint8_t> has_face(components.count, 0);
  for (Eigen::Index f = 0; f < frame.F.rows(); ++f) has_face[components.vertex_component[frame.F(f, 0)]] = 1;
  int without = 0, with_faces = 0;
  for (int c = 0; c < components.count; ++c) {
    with_faces += has_face[c];
    without += has_face[c] && !has_feature[c];
  }
  std::vector<std::string> warnings;
  if (without > 0)
    warnings.push_back(std::to_string(without) + " of " + std::to_string(with_faces) +
                       " mesh components have no feature: they keep their shape and stay untextured");

  // Commit: nothing below throws.
  points_ = std::move(new_points);
  pixels_ = std::move(new_pixels);
  selection_ = std::move(new_selection);
  covered_ = std::move(now);
  warnings_ = std::move(warnings);
  prior_scale_ = new_prior.scale();
  prior_ = std::move(new_prior);
  // Against the shape's own proportions, on the mesh and in the photo (the
  // subject's, much as the mesh's): pairs as far from a line as a long, thin
  // shape's own vertices are spread enough on it.
  const double shape_spread = second_spread(frame.V0);
  const auto relative = [&](double spread) { return shape_spread > 0 ? std::min(1.0, spread / shape_spread) : 0.0; };
  spread_ = std::min(relative(second_spread(selection_ * frame.V0)), relative(second_spread(pixels_)));
}

std::shared_ptr<const CameraWeights> FeatureTerm::weights(const std::shared_ptr<const DistanceTable>& table,
                                                          const PhotoParams& params, const ShapeFrame& frame) {
  std::vector<Eigen::Index> columns;
  columns.reserve(points_.size());
  for (const auto& p : points_) columns.push_back(table->column(p));
  if (weights_ && weights_->table == table) {
    if (weights_->beta == params.beta && weights_->epsilon == params.epsilon) return weights_;
    if (weights_.use_count() == 1) {
      // No one else reads the committed weights: re-weight them in place. A
      // cancelled step leaves them weighted for the new beta and epsilon,
      // which is what the next step asks for.
      auto& mine = const_cast<CameraWeights&>(*weights_);
      derive(mine, columns, covered_, params, frame);
      return weights_;
    }
  }
  auto fresh = std::make_shared<CameraWeights>();
  fresh->table = table;
  derive(*fresh, columns, covered_, params, frame);
  return fresh;
}

Eigen::MatrixXd FeatureTerm::local_cameras(const CameraWeights& w, const Eigen::MatrixXd& V, const PhotoParams& params,
                                           int step) const {
  Eigen::MatrixXd cameras = fit_local_cameras(w.W, positions(V), pixels_, prior_, params.tikhonov, V);
  if (!cameras.allFinite())
    throw SolverError("the camera fit gave non-finite values at iteration " + std::to_string(step) + " (beta " +
                      std::to_string(params.beta) + ", epsilon " + std::to_string(params.epsilon) +
                      "): the weights 1 / (epsilon + D^beta) span too many orders of magnitude");
  return cameras;
}

AffineCamera FeatureTerm::global_camera(const Eigen::MatrixXd& cameras, const CameraWeights& w,
                                        const Eigen::MatrixXd& V, const PhotoParams& params,
                                        const ShapeFrame& frame, std::optional<double> pinned_scale,
                                        int step) const {
  AffineCamera global;
  if (params.known_camera) {
    global = frame.camera_from_mesh_units(*params.known_camera);
  } else if (params.global_camera == GlobalCameraChoice::Paper) {
    global = AffineCamera::unpack(cameras.row(w.nearest));
  } else {
    const Eigen::MatrixXd X = positions(V);
    const RobustCameraFit fit = fit_robust_camera(X, pixels_, CameraModel::ScaledOrthographic);
    global = fit.camera;
    if (pinned_scale && global.scale() > 0) {
      // The outline term's gauge: its scale as first fitted, the offset refitted (robust weights).
      global.M *= *pinned_scale / global.scale();
      const double total = fit.weights.sum();
      if (total > 0) {
        Eigen::Vector2d c = Eigen::Vector2d::Zero();
        for (Eigen::Index j = 0; j < X.rows(); ++j)
          c += fit.weights(j) * (pixels_.row(j).transpose() - global.M * X.row(j).transpose());
        global.c = c / total;
      }
    }
  }
  if (!global.M.allFinite() || !global.c.allFinite())
    throw SolverError("the global camera fit gave non-finite values at iteration " + std::to_string(step));
  return global;
}

void FeatureTerm::add_global_constraints(const AffineCamera& camera, const CameraWeights& w, ConstraintSet& set) const {
  const Eigen::Matrix2d gram = camera.M * camera.M.transpose();
  const Eigen::Matrix2d frame_metric =
      gram.determinant() > 1e-24 * gram.squaredNorm() ? Eigen::Matrix2d(gram.inverse()) : Eigen::Matrix2d::Identity();
  for (std::size_t j = 0; j < points_.size(); ++j) {
    ProjectionConstraint c;
    c.point = points_[j];
    c.camera = camera;
    c.target = pixels_.row(static_cast<Eigen::Index>(j)).transpose();
    c.weight = w.omega(static_cast<Eigen::Index>(j)) * frame_metric;
    set.add(c);
  }
}

// Q_j = sum_i w'_ij M_i^T M_i and r_j = sum_i w'_ij M_i^T (p_j - c_i), w' = m_i w_ij / s0^2.
void FeatureTerm::add_local_constraints(const CameraWeights& w, const Eigen::MatrixXd& cameras,
                                        const ShapeFrame& frame, ConstraintSet& set) const {
  const Eigen::MatrixXd Wm = (frame.mass_fraction.asDiagonal() * w.W) / (prior_scale_ * prior_scale_);
  Eigen::MatrixXd G(cameras.rows(), 18);
  for (Eigen::Index i = 0; i < cameras.rows(); ++i) {
    const AffineCamera cam = AffineCamera::unpack(cameras.row(i));
    const Eigen::Matrix3d MtM = cam.M.transpose() * cam.M;
    const Eigen::Vector3d Mtc = cam.M.transpose() * cam.c;
    G.block<1, 9>(i, 0) = Eigen::Map<const Eigen::Matrix<double, 1, 9>>(MtM.data());
    G.block<1, 3>(i, 9) = cam.M.row(0);
    G.block<1, 3>(i, 12) = cam.M.row(1);
    G.block<1, 3>(i, 15) = Mtc.transpose();
  }
  const Eigen::MatrixXd H = Wm.transpose() * G; // #P by 18
  for (std::size_t j = 0; j < points_.size(); ++j) {
    const auto row = H.row(static_cast<Eigen::Index>(j));
    const Eigen::Matrix3d Q = Eigen::Map<const Eigen::Matrix3d>(row.segment<9>(0).eval().data());
    const Eigen::Vector3d r = row.segment<3>(9).transpose() * pixels_(j, 0) +
                              row.segment<3>(12).transpose() * pixels_(j, 1) - row.segment<3>(15).transpose();
    set.add_quadratic(points_[j], Q, r);
  }
}

double FeatureTerm::energy(const CameraWeights& w, const Eigen::MatrixXd& V, const Eigen::MatrixXd& cameras,
                           const PhotoParams& params, const ShapeFrame& frame) const {
  const Eigen::VectorXd misfit = local_camera_energies(w.W, positions(V), pixels_, cameras, prior_, params.tikhonov);
  return frame.mass_fraction.dot(misfit) / (prior_scale_ * prior_scale_);
}

} // namespace morphotex::core
