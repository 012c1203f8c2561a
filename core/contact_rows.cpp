/// @file contact_rows.cpp
#include "core/contact_rows.hpp"

#include <cmath>
#include <string>

#include <Eigen/Geometry>

#include "core/errors.hpp"
#include "core/point_embedding.hpp"

namespace softinv {

namespace {

constexpr double kFrameTolerance = 1e-6;  // on ‖n‖ − 1, n·t, t1 × t2 − n: frames come normalised from detection

void check_frame(const ContactPoint& c, std::size_t index) {
  const bool ok = c.normal.allFinite() && c.tangent1.allFinite() && c.tangent2.allFinite() &&
                  std::abs(c.normal.norm() - 1.0) < kFrameTolerance &&
                  std::abs(c.tangent1.norm() - 1.0) < kFrameTolerance &&
                  std::abs(c.normal.dot(c.tangent1)) < kFrameTolerance &&
                  (c.normal.cross(c.tangent1) - c.tangent2).norm() < kFrameTolerance;
  if (!ok) {
    throw InvalidArgument("add_contact_rows: expected an orthonormal frame (n, t1, t2 = n × t1) for contact " +
                          std::to_string(index) + ", got |n| = " + std::to_string(c.normal.norm()) +
                          ", |t1| = " + std::to_string(c.tangent1.norm()) + ", n·t1 = " +
                          std::to_string(c.normal.dot(c.tangent1)));
  }
}

Vec3 separation(const ContactPoint& c, const std::vector<Eigen::VectorXd>& x) {
  return point_position(c.a, x) - point_position(c.b, x);
}

void append(const ContactPoint& c, const Vec3& delta, ConstraintRows& rows) {
  const Vec3* dirs[3] = {&c.normal, &c.tangent1, &c.tangent2};
  for (int k = 0; k < 3; ++k) {
    const Index row = rows.add_row(delta[k]);
    rows.add_point(row, c.a, *dirs[k], 1.0);
    rows.add_point(row, c.b, *dirs[k], -1.0);
  }
}

}  // namespace

Vec3 contact_gaps(const ContactPoint& contact, const std::vector<Eigen::VectorXd>& x,
                  const std::vector<Eigen::VectorXd>& x_anchor) {
  const Vec3 r = separation(contact, x);
  const Vec3 slip = r - separation(contact, x_anchor);
  return {contact.normal.dot(r) + contact.gap_offset, contact.tangent1.dot(slip), contact.tangent2.dot(slip)};
}

void add_contact_rows(const ContactList& contacts, const std::vector<Eigen::VectorXd>& x, ConstraintRows& rows) {
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    check_frame(contacts[i], i);
    append(contacts[i], {contacts[i].normal.dot(separation(contacts[i], x)) + contacts[i].gap_offset, 0.0, 0.0}, rows);
  }
}

void add_contact_rows(const ContactList& contacts, const std::vector<Eigen::VectorXd>& x,
                      const std::vector<Eigen::VectorXd>& x_anchor, ConstraintRows& rows) {
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    check_frame(contacts[i], i);
    append(contacts[i], contact_gaps(contacts[i], x, x_anchor), rows);
  }
}

}  // namespace softinv
