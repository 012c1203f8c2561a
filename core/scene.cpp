#include "core/scene.hpp"

namespace softinv {

std::vector<Eigen::VectorXd> Scene::positions() const {
  std::vector<Eigen::VectorXd> x;
  x.reserve(static_cast<std::size_t>(num_bodies()));
  for (const auto& b : deformables) x.push_back(b->x);
  for (const auto& r : rigid_points) x.push_back(r.x);
  return x;
}

Index Scene::num_dofs() const {
  Index n = 0;
  for (const auto& b : deformables) n += b->num_dofs();
  return n + 3 * static_cast<Index>(rigid_points.size());
}

}  // namespace softinv
