#pragma once

#include "core/feature_term.h"
#include "core/outline_term.h"
#include "core/shape_frame.h"
#include "core/solver.h"

#include <memory>
#include <stop_token>
#include <string>
#include <vector>

namespace morphotex::core {

/// What one photo's term made of a step, before the solver commits it.
struct PhotoStep {
  std::shared_ptr<const CameraWeights> weights;
  Eigen::MatrixXd cameras; ///< #V by 8 per-vertex cameras, normalised units to pixels
  AffineCamera global;     ///< normalised units to pixels
  OutlinePairs pairs;
  std::shared_ptr<const std::vector<std::uint8_t>> silhouette; ///< the grown subject (evaluate)
};

/// One photo as a term of the solve: its features (FeatureTerm), its outline
/// (OutlineTerm), its settings and what of the shape it sees and textures.
/// The solver runs each phase of a step over every photo, merges their
/// constraints into one deformation, and commits every photo's step or none.
class PhotoTerm {
public:
  /// \throw InputError for features that do not determine a camera
  PhotoTerm(const ShapeFrame& frame, Photo photo, const PhotoParams& params);

  [[nodiscard]] const Photo& photo() const { return photo_; }
  [[nodiscard]] const PhotoParams& params() const { return params_; }
  [[nodiscard]] const FeatureTerm& features() const { return features_; }
  /// What survived: components without this photo's features, an empty subject.
  [[nodiscard]] std::vector<std::string> warnings() const;
  /// Why the photo's pull on the shape is held (its pairs nearly on one
  /// line, core::deformation_share), or empty when it is whole.
  [[nodiscard]] std::string held() const;

  /// New settings (a margin or outline change drops what depends on it).
  void set_params(const PhotoParams& params);
  /// New features. \throw InputError (nothing changed)
  void set_features(const ShapeFrame& frame, std::vector<Feature> features);
  /// Another photo of the same size or not, with its features. \throw InputError (nothing changed)
  void set_photo(const ShapeFrame& frame, Photo photo);
  /// A new solve from the current shape.
  void restart() { outline_.restart(); }

  // The phases of a step, in order; each changes only caches.
  void fit_cameras(PhotoStep& step, const std::shared_ptr<const DistanceTable>& table, const Eigen::MatrixXd& V,
                   const ShapeFrame& frame, int iteration);
  void fit_global_camera(PhotoStep& step, const Eigen::MatrixXd& V, const ShapeFrame& frame, int iteration) const;
  /// This photo's pull on the shape: its features, then its outline pairs (found here).
  void add_constraints(PhotoStep& step, const Eigen::MatrixXd& V, const ShapeFrame& frame,
                       const std::vector<std::uint8_t>& movable, DeformCamera deform_camera, ConstraintSet& set);
  /// The photo's terms at the new shape (normalised `V`, and `V_mesh` in mesh
  /// units), its cameras in mesh units and the faces it textures.
  [[nodiscard]] PhotoView evaluate(PhotoStep& step, const Eigen::MatrixXd& V, const Eigen::MatrixXd& V_mesh,
                                   const ShapeFrame& frame, std::stop_token stop) const;
  /// \param energy the step's whole energy, \param tolerance the solve's
  void commit(PhotoStep step, double energy, double tolerance, Eigen::Index vertex_count);

private:
  void resolve_margin();

  Photo photo_;
  PhotoParams params_;
  double margin_ = 0; ///< the silhouette margin in pixels
  FeatureTerm features_;
  OutlineTerm outline_;
  std::shared_ptr<const std::vector<std::uint8_t>> silhouette_; // grown subject: photo, margin
};

} // namespace morphotex::core
