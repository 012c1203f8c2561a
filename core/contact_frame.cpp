/// @file contact_frame.cpp
#include "core/contact_frame.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>

namespace softinv {
namespace {

/// Below this length the projected previous tangent is too close to the normal to define a direction.
constexpr double kMinProjectedTangent = 0.1;
/// Normals further apart than 45° are not the same contact.
const double kMinNormalCos = std::sqrt(0.5);

bool shares_node(const BodyPoint& p, const BodyPoint& q) {
  bool p_has = false;
  bool q_has = false;
  for (const Index i : p.nodes) {
    if (i < 0) continue;
    p_has = true;
    for (const Index j : q.nodes) {
      if (j == i) return true;
    }
  }
  for (const Index j : q.nodes) q_has = q_has || j >= 0;
  return !p_has && !q_has;  // two rigid points (no nodes) match each other
}

bool same_nodes(const BodyPoint& p, const BodyPoint& q) { return p.nodes == q.nodes; }

/// Key of a (body, node) pair for the lookup of previous contacts by their a-nodes.
std::uint64_t node_key(int body, Index node) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(body)) << 40) ^ static_cast<std::uint64_t>(node + 1);
}

/// Index into `previous` of the contact that continues c, or −1.
Index find_previous(const ContactPoint& c, const ContactList& previous,
                    const std::unordered_multimap<std::uint64_t, Index>& by_node) {
  Index best = -1;
  bool best_exact = false;
  double best_cos = kMinNormalCos;
  for (const Index node : c.a.nodes) {
    if (node < 0) continue;
    const auto [lo, hi] = by_node.equal_range(node_key(c.a.body, node));
    for (auto it = lo; it != hi; ++it) {
      const ContactPoint& p = previous[static_cast<std::size_t>(it->second)];
      if (p.a.body != c.a.body || p.b.body != c.b.body || !shares_node(p.b, c.b)) continue;
      const double cos = p.normal.dot(c.normal);
      if (cos < kMinNormalCos) continue;
      const bool exact = same_nodes(p.a, c.a) && same_nodes(p.b, c.b);
      if ((exact && !best_exact) || (exact == best_exact && cos > best_cos) || best < 0) {
        best = it->second;
        best_exact = exact;
        best_cos = cos;
      }
    }
  }
  return best;
}

}  // namespace

void set_default_tangents(ContactPoint& c) {
  const Vec3& n = c.normal;
  int axis = 0;
  n.cwiseAbs().minCoeff(&axis);
  c.tangent1 = n.cross(Vec3::Unit(axis)).normalized();
  c.tangent2 = n.cross(c.tangent1);
}

void carry_tangent(ContactPoint& c, const Vec3& previous_t1) {
  const Vec3 t = previous_t1 - previous_t1.dot(c.normal) * c.normal;
  const double len = t.norm();
  if (!(len >= kMinProjectedTangent)) {
    set_default_tangents(c);
    return;
  }
  c.tangent1 = t / len;
  c.tangent2 = c.normal.cross(c.tangent1);
}

void carry_tangent_frames(ContactList& current, const ContactList& previous) {
  std::unordered_multimap<std::uint64_t, Index> by_node;
  by_node.reserve(previous.size());
  for (std::size_t k = 0; k < previous.size(); ++k) {
    for (const Index node : previous[k].a.nodes) {
      if (node >= 0) by_node.emplace(node_key(previous[k].a.body, node), static_cast<Index>(k));
    }
  }
  for (ContactPoint& c : current) {
    const Index k = find_previous(c, previous, by_node);
    if (k >= 0) {
      carry_tangent(c, previous[static_cast<std::size_t>(k)].tangent1);
    } else {
      set_default_tangents(c);
    }
  }
}

const ContactList& ContactTracker::track(ContactList contacts) {
  carry_tangent_frames(contacts, previous_);
  previous_ = std::move(contacts);
  return previous_;
}

}  // namespace softinv
