#include "core/quality.h"

namespace morphotex::core {

Eigen::VectorXd reprojection_errors(const std::vector<Feature>& features, const Eigen::MatrixXd& V,
                                    const AffineCamera& camera) {
  Eigen::VectorXd errors(static_cast<Eigen::Index>(features.size()));
  for (std::size_t j = 0; j < features.size(); ++j)
    errors(static_cast<Eigen::Index>(j)) = (camera.project(features[j].point.position(V)) - features[j].pixel).norm();
  return errors;
}

namespace {

double signed_area(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}

} // namespace

int flipped_textured_faces(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& uv,
                           const std::vector<std::uint8_t>& textured, const AffineCamera& camera) {
  int flipped = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    if (static_cast<std::size_t>(f) >= textured.size() || !textured[f]) continue;
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    const double seen = signed_area(camera.project(V.row(a).transpose()), camera.project(V.row(b).transpose()),
                                    camera.project(V.row(c).transpose()));
    const double in_photo = signed_area(uv.row(a).transpose(), uv.row(b).transpose(), uv.row(c).transpose());
    if (seen * in_photo < 0) ++flipped;
  }
  return flipped;
}

} // namespace morphotex::core
