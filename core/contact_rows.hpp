#pragma once
/// @file contact_rows.hpp
/// Contact rows from detected contacts (core/contact_point.hpp): per contact a normal row and two tangent
/// rows, in that order, between point a (of a body) and point b (of a body, or a rigid obstacle without
/// DoFs, body < 0; a rigid 3-DoF fingertip is a body whose point is node 0 with weight 1).
///
/// With r(x) = p_a(x) − p_b(x):
///   normal:   δ_n(x) = n·r(x) + gap_offset: the gap at x (≥ 0 separated, < 0 interpenetrating), mm;
///             gap_offset (ContactPoint) carries what the positions do not show (contact distance, radius);
///   tangents: δ_tk(x) = t_k·(r(x) − r(x_anchor)), k = 1, 2: the relative tangential displacement of the two
///             points since the anchor configuration, mm.
/// H = ∂δ/∂x: ±n (±t_k) times the points' barycentric weights, + on a's nodes, − on b's. λ_n ≥ 0 pushes a
/// along +n and b along −n (separating them); sticking (δ_t = 0) keeps the points from sliding.
///
/// Anchor choice. Without an anchor (add_contact_rows(contacts, x, rows)) the anchor is x itself, the
/// free-motion positions the contacts were detected at: δ_t,free = 0, so a sticking contact keeps the two
/// points from sliding relative to each other during the correction. With x_anchor (for instance the
/// positions at the start of the step, as SOFA's friction constraints do), δ_t,free is the tangential slip
/// of the free motion and sticking also undoes it.

#include <vector>

#include "core/constraint_rows.hpp"

namespace softinv {

/// (δ_n, δ_t1, δ_t2) of a contact at x, with anchor positions x_anchor (see the file comment), mm.
/// Throws InvalidArgument on a body or node out of range.
Vec3 contact_gaps(const ContactPoint& contact, const std::vector<Eigen::VectorXd>& x,
                  const std::vector<Eigen::VectorXd>& x_anchor);

/// Appends 3 rows per contact, in list order (normal, t1, t2), with the anchor at x:
/// δ_free = (n·r(x) + gap_offset, 0, 0).
/// Throws InvalidArgument naming the contact when its frame (n, t1, t2) is not orthonormal within 1e-6.
void add_contact_rows(const ContactList& contacts, const std::vector<Eigen::VectorXd>& x, ConstraintRows& rows);

/// As above with explicit anchor positions: δ_free = contact_gaps(c, x, x_anchor).
void add_contact_rows(const ContactList& contacts, const std::vector<Eigen::VectorXd>& x,
                      const std::vector<Eigen::VectorXd>& x_anchor, ConstraintRows& rows);

}  // namespace softinv
