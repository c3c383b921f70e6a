#pragma once

#include "core/mesh.h"

#include <vector>

namespace morphotex::core {

/// Unit sphere by repeated 4-to-1 subdivision of an icosahedron (10 * 4^n + 2 vertices).
[[nodiscard]] Mesh icosphere(int subdivisions);

/// A flat grid in the z = 0 plane over [0, width] x [0, height], nx by ny quads split in two.
[[nodiscard]] Mesh grid_plane(int nx, int ny, double width, double height);

/// A closed capsule along the x axis: a cylinder of the given radius over
/// [-half_length, half_length] with hemispherical caps. `segments` around, `rings`
/// along the cylinder (caps get segments / 4 rings each).
[[nodiscard]] Mesh capsule(double half_length, double radius, int segments, int rings);

/// A closed upright cylinder (a plain bottle): the y axis from 0 to `height`,
/// flat caps of `cap_rings` rings each, `rings` along the side.
[[nodiscard]] Mesh closed_cylinder(double radius, double height, int segments, int rings, int cap_rings);

/// Bends a shape that lies along the x axis about the z axis: the centre line
/// turns by `angle` radians, smoothly over x in [joint - half_width, joint + half_width],
/// and every cross-section moves rigidly with it (an isometry of the centre line).
[[nodiscard]] Eigen::MatrixXd bend_about_z(const Eigen::MatrixXd& V, double angle, double joint, double half_width);

/// `count` of the candidate vertices spread by farthest-point sampling
/// (Euclidean distance on V), starting from candidates[first].
[[nodiscard]] std::vector<int> farthest_point_samples(const Eigen::MatrixXd& V, const std::vector<int>& candidates,
                                                      int count, std::size_t first = 0);

/// Loop subdivision of a closed manifold triangle mesh (each face into four).
[[nodiscard]] Mesh loop_subdivide(const Mesh& mesh);

/// Each face into four at its edges' midpoints, nothing moved: the surface
/// and every face's shape stay (a sliver becomes four slivers), as a
/// scanner's or CAD export's densified mesh keeps its flaws.
[[nodiscard]] Mesh midpoint_subdivide(const Mesh& mesh);

} // namespace morphotex::core
