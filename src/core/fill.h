#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace morphotex::core {

/// A photo's pixels as the fill reads them: RGBA rows top first.
struct PhotoPixels {
  int width = 0, height = 0;
  const std::uint8_t* rgba = nullptr;
};

/// Colour for the faces no photo textures.
struct SurfaceFill {
  /// #V by 3, in [0, 1]: at a vertex of a face that wears a photo, the mean
  /// of its photos' colours at its photo coordinates; elsewhere the fill.
  Eigen::MatrixXf colour;
  std::vector<std::uint8_t> coloured; ///< #V: 1 where `colour` holds a colour
  std::vector<std::uint8_t> filled;   ///< #F: 1 where no photo textures the face and the fill colours it
};

/// Fills the colour of the surface no photo sees from the faces around it:
/// each vertex of a face that wears a photo takes that photo's colour at its
/// photo coordinates (the mean over its textured faces' photos), and every
/// other vertex the harmonic interpolation of those colours (the graph
/// Laplacian's equation with the textured vertices fixed), so that the fill is
/// smooth and meets the photos without a step. Parts of the mesh that no
/// textured face reaches stay without colour.
/// \param face_photo #F, the photo each face wears (-1: none)
/// \param uvs each photo's #V by 2 photo coordinates in pixels
/// \param gains, offsets where given, each photo's colour correction
///        (core::ColourLevels), applied to its colours before they spread
[[nodiscard]] SurfaceFill fill_surface(const Eigen::MatrixXi& F, Eigen::Index vertex_count,
                                       const std::vector<std::int8_t>& face_photo,
                                       const std::vector<const Eigen::MatrixXd*>& uvs,
                                       const std::vector<PhotoPixels>& photos,
                                       const std::vector<Eigen::Array3f>& gains = {},
                                       const std::vector<Eigen::Array3f>& offsets = {});

/// The photo's colour at a photo coordinate (pixels, the top-left pixel's
/// centre at (0.5, 0.5)), bilinear and clamped to the border, in [0, 1].
[[nodiscard]] Eigen::Vector3f sample_photo(const PhotoPixels& photo, const Eigen::Vector2d& pixel);

} // namespace morphotex::core
