#include "core/draw_arrays.h"

namespace morphotex::core {

namespace {

template <typename T>
std::shared_ptr<const std::vector<T>> shared_unless_equal(std::vector<T> values,
                                                         const std::shared_ptr<const std::vector<T>>& before) {
  if (before && *before == values) return before;
  return std::make_shared<const std::vector<T>>(std::move(values));
}

std::vector<float> row_major_floats(const Eigen::MatrixXd& M) {
  std::vector<float> out(static_cast<std::size_t>(M.size()));
  for (Eigen::Index r = 0; r < M.rows(); ++r)
    for (Eigen::Index c = 0; c < M.cols(); ++c) out[static_cast<std::size_t>(r * M.cols() + c)] = static_cast<float>(M(r, c));
  return out;
}

} // namespace

DrawArrays DrawArrays::make(const Eigen::MatrixXd& V, const Eigen::MatrixXd& normals, const Eigen::MatrixXd& cameras,
                            const std::vector<std::uint8_t>& textured, const std::vector<float>& stretch,
                            const DrawArrays* previous) {
  const DrawArrays none;
  const DrawArrays& before = previous ? *previous : none;
  DrawArrays out;
  out.positions = shared_unless_equal(row_major_floats(V), before.positions);
  out.normals = shared_unless_equal(row_major_floats(normals), before.normals);
  out.cameras = shared_unless_equal(row_major_floats(cameras), before.cameras);
  out.textured = shared_unless_equal(textured, before.textured);
  out.stretch = shared_unless_equal(stretch, before.stretch);
  return out;
}

std::vector<std::uint8_t> fragment_edge_flags(const Eigen::MatrixXi& F, const std::vector<std::uint8_t>& wears,
                                              const std::vector<std::uint8_t>& free) {
  const auto faces = static_cast<std::size_t>(F.rows());
  std::vector<std::uint8_t> flags(faces, 0), beside(F.size() > 0 ? static_cast<std::size_t>(F.maxCoeff()) + 1 : 0, 0);
  for (std::size_t f = 0; f < faces && f < wears.size(); ++f)
    if (wears[f]) {
      flags[f] = 1;
      for (int k = 0; k < 3; ++k) beside[static_cast<std::size_t>(F(static_cast<Eigen::Index>(f), k))] = 1;
    }
  for (std::size_t f = 0; f < faces && f < free.size(); ++f) {
    if (flags[f] || !free[f]) continue;
    const auto face = static_cast<Eigen::Index>(f);
    if (beside[static_cast<std::size_t>(F(face, 0))] || beside[static_cast<std::size_t>(F(face, 1))] ||
        beside[static_cast<std::size_t>(F(face, 2))])
      flags[f] = 2;
  }
  return flags;
}

} // namespace morphotex::core
