#pragma once

#include "core/cameras.h"
#include "core/nearest_pixel.h"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <vector>

namespace morphotex::core {

/// Every edge once: its two vertices, the face on one side and the face on
/// the other (-1 on a boundary).
[[nodiscard]] std::vector<Eigen::Vector4i> edge_faces(const Eigen::MatrixXi& F);

/// The photo subject's outline: for every pixel the nearest outline pixel (a
/// subject pixel beside a background one; the photo's frame is no outline)
/// and, per outline pixel, the outward normal (minus the alpha gradient).
struct SubjectOutline {
  NearestPixels nearest;
  std::vector<Eigen::Vector2f> normal; ///< per pixel; meaningful on outline pixels
  int width = 0, height = 0;

  /// \param alpha the subject where >= 128, row-major width x height
  [[nodiscard]] static SubjectOutline build(const std::vector<std::uint8_t>& alpha, int width, int height);
};

/// The mesh's contour under an affine camera, as far as the camera sees it:
/// the vertices of edges between a face turned towards it and one turned
/// away, and of boundary edges, that no nearer part hides (a coarse depth
/// buffer over the width x height photo, at most 512 pixels across).
/// \param edges edge_faces(F)
[[nodiscard]] std::vector<int> visible_contour_vertices(const Eigen::MatrixXi& F,
                                                        const std::vector<Eigen::Vector4i>& edges,
                                                        const Eigen::MatrixXd& V, const AffineCamera& camera,
                                                        int width, int height);

/// The visible contour vertices that make the mesh's outline under the
/// camera: just beyond each along its normal's projection (two pixels of the
/// coarse depth buffer) no other part of the mesh is seen. An inner contour
/// (a leg in front of the body) has no counterpart in the photo's outline.
/// \param normals per-vertex unit normals of V
[[nodiscard]] std::vector<int> outline_contour_vertices(const Eigen::MatrixXi& F,
                                                        const std::vector<Eigen::Vector4i>& edges,
                                                        const Eigen::MatrixXd& V, const Eigen::MatrixXd& normals,
                                                        const AffineCamera& camera, int width, int height);

/// Where the photo subject's outline crosses the line p + t d (d a unit
/// direction, e.g. a rim's outward normal in the photo) going out of the
/// subject: the subject behind, along -d, the background ahead. The crossing
/// nearest to p with |t| <= reach, or nothing. An outline facing back at the
/// rim (the far side of a gap between two parts) is never one.
/// \param alpha the subject where >= 128, row-major width x height
[[nodiscard]] std::optional<Eigen::Vector2d> outline_crossing(const std::vector<std::uint8_t>& alpha, int width,
                                                              int height, const Eigen::Vector2d& p,
                                                              const Eigen::Vector2d& d, double reach);

/// Where a rim seen at p in the photo, whose outward direction there is
/// `rim_out` (its normal's projection), meets the photo subject's outline:
/// the nearest outline pixel when the outline faces the rim's way (within
/// 60 degrees), else the nearest outline crossing along rim_out that does
/// (the nearest pixel across a gap between two parts is the other part's,
/// facing back; without `search_along_rim`, nothing then). Nothing beyond
/// `reach` pixels.
struct OutlineTarget {
  Eigen::Vector2d pixel;  ///< on the outline
  Eigen::Vector2d normal; ///< the outline's outward unit normal there
};
[[nodiscard]] std::optional<OutlineTarget> outline_target(const SubjectOutline& outline,
                                                          const std::vector<std::uint8_t>& alpha,
                                                          const Eigen::Vector2d& p, const Eigen::Vector2d& rim_out,
                                                          double reach, bool search_along_rim = true);

/// A proposed feature pair along the outline: a contour vertex and the
/// subject's outline pixel nearest to where the camera puts it.
struct OutlineSuggestion {
  int vertex = -1;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double gap = 0; ///< pixels from the vertex's projection to the pixel
};

/// Pairs that would pull the mesh's contour onto the photo subject's
/// outline, for the user to accept or drop: outline contour vertices whose
/// projection is more than `min_gap` and at most `reach` pixels from the
/// outline, matched to the nearest outline pixel, spread along the outline
/// (farthest points), none within `spacing` pixels of an existing
/// feature's pixel or of another suggestion. At most `count`, the widest
/// gaps first.
[[nodiscard]] std::vector<OutlineSuggestion>
suggest_outline_pairs(const Eigen::MatrixXi& F, const Eigen::MatrixXd& V, const AffineCamera& camera,
                      const std::vector<std::uint8_t>& alpha, int width, int height,
                      const std::vector<Eigen::Vector2d>& existing_pixels, int count, double min_gap, double reach,
                      double spacing);

} // namespace morphotex::core
