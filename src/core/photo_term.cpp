#include "core/photo_term.h"

#include "core/error.h"
#include "core/operators.h"
#include "core/raster.h"
#include "core/visibility.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace morphotex::core {

namespace {

/// Per face: 0.5 log2(photo area / (3D area * scale^2)); 0 = no stretch.
std::vector<float> face_stretch(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& uv,
                                double scale) {
  const Eigen::VectorXd area = face_areas(V, F);
  std::vector<float> stretch(static_cast<std::size_t>(F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector2d a = uv.row(F(f, 1)) - uv.row(F(f, 0));
    const Eigen::Vector2d b = uv.row(F(f, 2)) - uv.row(F(f, 0));
    const double ratio = 0.5 * std::abs(a.x() * b.y() - a.y() * b.x()) / std::max(1e-30, area(f) * scale * scale);
    stretch[f] = static_cast<float>(0.5 * std::log2(std::max(ratio, 1e-6)));
  }
  return stretch;
}

/// With the outline on, the features pull this many times harder in the
/// deformation. The outline's pairs, together as strong as all features, would
/// otherwise drag them off their pixels wherever the photo's subject and the
/// mesh disagree (another animal, a cup's handle on a bottle), and a feature
/// is the user's word where an outline pixel is only a guess at a match.
/// Measured (docs/accuracy.md): at 3 every demo's features land closer than
/// with the features alone and the IoU stays; at 2 the bottle's are 24 %
/// further; on the ground-truth cases 3 is as close as 1. Eq. 1's energy, which
/// the convergence test and the outline's settling follow, keeps the features
/// at their own weight: the stiffness is the deformation's, not the report's.
constexpr double kFeatureStiffnessWithOutline = 3.0;

} // namespace

PhotoTerm::PhotoTerm(const ShapeFrame& frame, Photo photo, const PhotoParams& params)
    : photo_(std::move(photo)), params_(params) {
  features_.adopt(frame, photo_.features);
  resolve_margin();
}

std::vector<std::string> PhotoTerm::warnings() const {
  std::vector<std::string> out = features_.warnings();
  if (!photo_.alpha.empty() &&
      std::all_of(photo_.alpha.begin(), photo_.alpha.end(), [](std::uint8_t a) { return a < 128; }))
    out.push_back(photo_.alpha_from_mask
                      ? "the scene's mask covers no pixel of the photo: it shows no subject, so no face is textured"
                      : "the photo's alpha channel is transparent everywhere: it shows no subject, so no face is "
                        "textured");
  return out;
}

void PhotoTerm::resolve_margin() {
  const double margin = params_.silhouette_margin >= 0 ? params_.silhouette_margin
                                                       : 0.05 * std::hypot(photo_.image_width, photo_.image_height);
  if (margin != margin_) silhouette_.reset();
  margin_ = margin;
}

void PhotoTerm::set_params(const PhotoParams& params) {
  params_ = params;
  resolve_margin();
}

void PhotoTerm::set_features(const ShapeFrame& frame, std::vector<Feature> features) {
  features_.adopt(frame, features);
  photo_.features = std::move(features);
}

void PhotoTerm::set_photo(const ShapeFrame& frame, Photo photo) {
  const bool same = photo.image_width == photo_.image_width && photo.image_height == photo_.image_height &&
                    photo.alpha == photo_.alpha;
  features_.adopt(frame, photo.features); // first: it may refuse them, and then nothing changed
  if (same) photo.known_outline = std::move(photo_.known_outline);
  photo_ = std::move(photo);
  if (!same) {
    photo_.known_outline.clear(); // its pixels are the old photo's
    silhouette_.reset();
    outline_.photo_changed();
    margin_ = -1; // a default margin follows the photo's size
    resolve_margin();
  }
}

void PhotoTerm::fit_cameras(PhotoStep& step, const std::shared_ptr<const DistanceTable>& table,
                            const Eigen::MatrixXd& V, const ShapeFrame& frame, int iteration) {
  step.weights = features_.weights(table, params_, frame);
  step.cameras = features_.local_cameras(*step.weights, V, params_, iteration);
}

void PhotoTerm::fit_global_camera(PhotoStep& step, const Eigen::MatrixXd& V, const ShapeFrame& frame,
                                  int iteration) const {
  step.global = features_.global_camera(step.cameras, *step.weights, V, params_, frame, outline_.pinned_scale(),
                                        iteration);
}

void PhotoTerm::add_constraints(PhotoStep& step, const Eigen::MatrixXd& V, const ShapeFrame& frame,
                                const std::vector<std::uint8_t>& movable, DeformCamera deform_camera,
                                ConstraintSet& set) {
  // Pairs that cannot pin the shape pull less or not at all (deformation_share).
  const double share = deformation_share(features_.spread()) * std::clamp(params_.shape_weight, 0.0, 1.0);
  if (share <= 0) return;
  ConstraintSet own;
  if (deform_camera == DeformCamera::Local) {
    features_.add_local_constraints(*step.weights, step.cameras, frame, own);
  } else {
    if (OutlineTerm::active(photo_, params_, deform_camera)) {
      ConstraintSet features;
      features_.add_global_constraints(step.global, *step.weights, features);
      own.add_scaled(features, kFeatureStiffnessWithOutline);
      step.pairs = outline_.pairs(frame, V, step.global, step.weights->omega.sum(), movable, photo_, params_);
      OutlineTerm::add_constraints(step.pairs, step.global, own);
    } else {
      features_.add_global_constraints(step.global, *step.weights, own);
    }
  }
  if (share >= 1) {
    set.add_scaled(own, 1.0);
    return;
  }
  set.add_scaled(own, share);
}

std::string PhotoTerm::held() const {
  if (params_.shape_weight <= 0) return {}; // it never pulls the shape
  const double spread = features_.spread();
  if (deformation_share(spread) >= 1) return {};
  char text[240];
  std::snprintf(text, sizeof text,
                "the shape is %s: the pairs lie nearly on one line (spread %.2f; the shape follows them from %.2f): "
                "add a pair away from that line",
                spread <= kHeldSpread ? "held" : "partly held", spread, kFreeSpread);
  return text;
}

PhotoView PhotoTerm::evaluate(PhotoStep& step, const Eigen::MatrixXd& V, const Eigen::MatrixXd& V_mesh,
                              const ShapeFrame& frame, std::stop_token stop) const {
  PhotoView view;
  view.photo_term = features_.energy(*step.weights, V, step.cameras, params_, frame);
  // The outline pairs are re-found every step (an ICP-style correspondence): the term is measured on this step's.
  view.outline_term = OutlineTerm::energy(step.pairs, step.global, V);
  view.outline_pairs = static_cast<int>(step.pairs.vertex.size());
  view.cameras = frame.cameras_to_mesh_units(step.cameras);
  view.global_camera = frame.camera_to_mesh_units(step.global);
  view.uv = project_with_cameras(view.cameras, V_mesh);
  throw_if_cancelled(stop);
  VisibilitySettings vis;
  vis.grazing_angle_degrees = params_.grazing_angle_degrees;
  step.silhouette = silhouette_;
  if (!photo_.alpha.empty() && !step.silhouette)
    step.silhouette = std::make_shared<const std::vector<std::uint8_t>>(
        grow_silhouette(photo_.alpha, photo_.image_width, photo_.image_height, margin_));
  static const std::vector<std::uint8_t> no_silhouette;
  view.textured = textured_faces(V_mesh, frame.F, view.cameras, view.uv, view.global_camera, photo_.image_width,
                                 photo_.image_height, vis, step.silhouette ? *step.silhouette : no_silhouette,
                                 features_.covered());
  throw_if_cancelled(stop);
  view.stretch = face_stretch(V_mesh, frame.F, view.uv, view.global_camera.scale());
  return view;
}

void PhotoTerm::commit(PhotoStep step, double energy, double tolerance, Eigen::Index vertex_count) {
  features_.commit(std::move(step.weights));
  silhouette_ = std::move(step.silhouette);
  const bool pin_scale = !params_.known_camera && params_.global_camera == GlobalCameraChoice::Robust;
  outline_.commit(std::move(step.pairs), step.global, pin_scale, energy, tolerance, vertex_count);
}

} // namespace morphotex::core
