#pragma once

#include "core/cameras.h"
#include "core/linear_solver.h"
#include "core/surface_point.h"

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <memory>
#include <stop_token>
#include <vector>

namespace morphotex::core {

enum class DeformMode {
  Laplacian, ///< Laplacian coordinates (the paper's Eq. 3): one sparse solve, no rotations
  Arap,      ///< as-rigid-as-possible (Sorkine & Alexa 2007) plus rotated Laplacian coordinates for bending
  SrArap,    ///< as-rigid-as-possible with smoothed rotations (SR-ARAP, Levi & Gotsman 2014)
  Asap       ///< as-similar-as-possible: Arap whose local transforms may also scale, the scales smooth
};

struct DeformSettings {
  DeformMode mode = DeformMode::Arap;
  double alpha = 0.5;        ///< weight of the photo term against the detail term, in [0, 1]
  /// Bending stiffness, times the surface area. Arap: weight of
  /// sum_i m_i ||(M^-1 K V')_i - R_i (M^-1 K V0)_i||^2, the rest mean-curvature
  /// normals turned by each vertex's rotation (rotation-invariant, resists
  /// dimples at point constraints). SrArap: weight of the rotation smoothness
  /// sum_ij w_ij ||R_i - R_j||^2.
  double bending = 0.01;
  double anchor = 1e-2;      ///< weak pull of every vertex to where it is (makes every alpha solvable)
  /// Asap: the log-scales s_i of the local transforms minimise
  /// sum_i (s_i - fit_i)^2 + smoothness sum_ij wbar_ij (s_i - s_j)^2 + prior sum_i s_i^2
  /// (wbar: each vertex's edge weights normalised), so that parts grow and
  /// shrink as wholes and sizes drift back to 1 where nothing asks otherwise.
  double scale_smoothness = 4.0;
  double scale_prior = 0.05;
  int arap_iterations = 2;   ///< local/global rounds per call
  LinearSolverKind linear_solver = LinearSolverKind::Cholmod;

  [[nodiscard]] bool operator==(const DeformSettings&) const = default;
};

/// One residual of the photo term on a surface point x of the shape:
///   (M x + c - target)^T weight (M x + c - target).
/// `weight` is a symmetric positive semi-definite 2x2 matrix: w I pulls the
/// point onto its pixel's ray, w n n^T only across a line with normal n (a
/// contour constraint). Any affine camera: the global one, a vertex's own, a
/// second photo's.
struct ProjectionConstraint {
  SurfacePoint point;
  AffineCamera camera;
  Eigen::Vector2d target = Eigen::Vector2d::Zero();
  Eigen::Matrix2d weight = Eigen::Matrix2d::Identity();
};

/// The photo term as data: a sum of quadratics x^T Q x - 2 r^T x + constant in
/// the positions x of surface points. Constraints on the same point are summed
/// into one term, so that the deformation's low-rank update has at most rank 3
/// per distinct point, whatever the number of constraints.
class ConstraintSet {
public:
  struct Term {
    SurfacePoint point;
    Eigen::Matrix3d Q = Eigen::Matrix3d::Zero(); ///< symmetric positive semi-definite
    Eigen::Vector3d r = Eigen::Vector3d::Zero();
  };

  void add(const ProjectionConstraint& constraint);
  /// Adds x^T Q x - 2 r^T x + constant on the point's position x.
  void add_quadratic(const SurfacePoint& point, const Eigen::Matrix3d& Q, const Eigen::Vector3d& r,
                     double constant = 0);

  /// Adds `other`'s terms times `factor` (a photo's share of the deformation).
  void add_scaled(const ConstraintSet& other, double factor);

  [[nodiscard]] const std::vector<Term>& terms() const { return terms_; }
  [[nodiscard]] bool empty() const { return terms_.empty(); }
  /// The term's value on the shape V (#V by 3).
  [[nodiscard]] double energy(const Eigen::MatrixXd& V) const;

private:
  Term& term_at(const SurfacePoint& point);
  std::vector<Term> terms_;
  double constant_ = 0;
};

/// The closest rotation R (det +1) to C in the Frobenius norm: the R maximising tr(R^T C).
[[nodiscard]] Eigen::Matrix3d closest_rotation(const Eigen::Matrix3d& C);

/// The shape operators of a rest shape that several parts of the solver
/// need: built once per shape (the cotangent matrix is the costliest).
struct ShapeOperators {
  Eigen::SparseMatrix<double> cotan; ///< K, cotangents of sliver faces clamped (ARAP's edge weights)
  /// K without the sliver faces, for the curvature normals M^-1 K V: the
  /// bending term K M^-1 K squares a clamped cotangent and divides it by a
  /// sliver's near-zero area, past what a double's factorisation resolves.
  /// Empty where no face is a sliver: `cotan` itself.
  Eigen::SparseMatrix<double> curvature;
  Eigen::VectorXd mass;              ///< lumped vertex areas
  double area = 0;                   ///< total surface area
  int clamped_faces = 0;             ///< faces whose cotangents were clamped

  [[nodiscard]] static ShapeOperators build(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);
};

/// Detail-preserving deformation with a photo term (Huang et al. 2006):
/// minimises (1 - alpha) E_detail(V') + alpha E_photo(V') + anchor, where
/// E_photo is a ConstraintSet given at each call. All positions are in the
/// solver's normalised units.
///
/// What it caches, and what rebuilds it: the factor of A = (1 - alpha) detail
/// + anchor (one matrix for the three axes) lives as long as the Deformer
/// (rest shape, mode, alpha, bending); the columns A^-1 s_j of the constraint
/// points are kept per point, so that a new point costs one back-substitution
/// and a moved target nothing. The photo term is a low-rank update of the
/// 3N x 3N system, solved by Woodbury's identity on A's factor: the image
/// axes may be coupled (any camera, any 2x2 weight).
///
/// deform() changes no result-bearing state: rotations come in and go out,
/// and the caches it fills depend only on the rest shape and the points.
class Deformer {
public:
  /// \param V0 #V by 3 rest shape, \param operators its cotangent matrix and masses
  /// \param movable #V flags: vertices that may move (components with features)
  Deformer(const Eigen::MatrixXd& V0, const ShapeOperators& operators,
           std::vector<std::uint8_t> movable, const DeformSettings& settings);
  ~Deformer();
  Deformer(const Deformer&) = delete;
  Deformer& operator=(const Deformer&) = delete;

  struct Result {
    Eigen::MatrixXd V;                    ///< the deformed shape
    /// The last local step's rotations, fitted to the shape its round started
    /// from (identities in Laplacian mode); the next call starts from them.
    std::vector<Eigen::Matrix3d> rotations;
    double detail = 0; ///< E_detail of V with these rotations
  };

  /// arap_iterations local/global rounds from the shape V and the rotations
  /// `rotations` (empty: identities). \throw Cancelled when stop is requested (checked within rounds)
  [[nodiscard]] Result deform(const Eigen::MatrixXd& V, const std::vector<Eigen::Matrix3d>& rotations,
                              const ConstraintSet& photo, std::stop_token stop = {}) const;

  /// E_detail of V with the given rotations (ARAP) or against the rest
  /// Laplacian coordinates (Laplacian mode). 0 at the rest shape.
  [[nodiscard]] double detail_energy(const Eigen::MatrixXd& V, const std::vector<Eigen::Matrix3d>& rotations) const;

  /// The rotations of the local step fitted to V, starting from `rotations`
  /// (SR-ARAP's sweep reads its neighbours'). Laplacian mode: identities.
  [[nodiscard]] std::vector<Eigen::Matrix3d> fit_rotations(const Eigen::MatrixXd& V,
                                                           std::vector<Eigen::Matrix3d> rotations) const;

  /// Back-substitutions for constraint points so far: one per point new to
  /// the deformation (a point it solved for lately costs none).
  [[nodiscard]] std::size_t columns_solved() const;

  /// How much the anchor had to be raised for the system to factor (1: not
  /// at all; 100 or 10^4 on a mesh of needles), and where it first broke
  /// down (-1 when it did not); {1, -1} until the first deform().
  struct AnchorRaise {
    double factor = 1;
    long vertex = -1;
  };
  [[nodiscard]] AnchorRaise anchor_raise() const;

  [[nodiscard]] const DeformSettings& settings() const { return settings_; }

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  DeformSettings settings_;
};

} // namespace morphotex::core
