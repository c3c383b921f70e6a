#pragma once

#include "core/cameras.h"
#include "core/contour.h"
#include "core/deformation.h"
#include "core/shape_frame.h"
#include "core/solver.h"

#include <Eigen/Core>

#include <limits>
#include <memory>
#include <optional>
#include <vector>

namespace morphotex::core {

/// Contour vertices matched to the photo subject's outline: the outline term's data.
struct OutlinePairs {
  std::vector<int> vertex;
  std::vector<Eigen::Vector2d> target, normal;
  std::vector<double> weight;
};

/// One photo's outline term: the shape's visible contour under the photo's
/// global camera pulled across the subject's outline (point to line, an
/// ICP-style correspondence re-found each step until it settles). It owns
/// the pairs' settle state and the camera gauge it needs; the term's data
/// comes from `pairs`, which changes only caches.
class OutlineTerm {
public:
  /// Whether the term pulls at all: on, a silhouette or known pairs, the global-camera deformation.
  [[nodiscard]] static bool active(const Photo& photo, const PhotoParams& params, DeformCamera deform_camera);

  /// This step's pairs on the shape V (normalised units): the settled ones, the
  /// photo's known outline, or the contour's own search.
  /// \param omega_sum the features' total weight, which the pairs match at silhouette = 1
  /// \param movable the vertices the deformation may move
  [[nodiscard]] OutlinePairs pairs(const ShapeFrame& frame, const Eigen::MatrixXd& V, const AffineCamera& global,
                                   double omega_sum, const std::vector<std::uint8_t>& movable, const Photo& photo,
                                   const PhotoParams& params);
  static void add_constraints(const OutlinePairs& pairs, const AffineCamera& global, ConstraintSet& set);
  /// The term of `pairs` at the shape V (normalised units).
  [[nodiscard]] static double energy(const OutlinePairs& pairs, const AffineCamera& global, const Eigen::MatrixXd& V);

  /// With the outline term the global camera keeps the scale of this solve's
  /// first fit: a shape shrunk by s seen by a camera grown by 1 / s meets the
  /// same pixels, and asap's detail energy, which shrinks with the shape,
  /// would slide the two along that way step after step.
  [[nodiscard]] std::optional<double> pinned_scale() const { return pinned_scale_; }

  /// A step's pairs taken: the vertices pulled, the gauge, the settle state
  /// (\param energy the step's whole energy, \param tolerance the solve's).
  void commit(OutlinePairs pairs, const AffineCamera& global, bool pin_scale, double energy, double tolerance,
              Eigen::Index vertex_count);
  /// A new solve (an edit): the pairs are searched again, the gauge is free.
  void restart();
  /// Another photo: its outline is traced again.
  void photo_changed() { outline_.reset(); }

private:
  OutlinePairs weighted(OutlinePairs pairs, const AffineCamera& global, double omega_sum,
                        const PhotoParams& params) const;
  void carry_on_known_columns(OutlinePairs& pairs, const std::vector<int>& rim, const ShapeFrame& frame,
                              const Eigen::MatrixXd& V, const std::vector<std::uint8_t>& movable,
                              const AffineCamera& global) const;

  std::shared_ptr<const SubjectOutline> outline_; // the photo's, traced once
  std::vector<std::uint8_t> pulled_;              // vertices pulled in this solve's steps
  // The pairs settle (kOutlineSettleSteps): the best energy so far, the
  // steps since, and once settled the pairs kept.
  double best_energy_ = std::numeric_limits<double>::infinity();
  int steps_since_best_ = 0;
  std::optional<OutlinePairs> settled_;
  std::optional<double> pinned_scale_;
};

} // namespace morphotex::core
