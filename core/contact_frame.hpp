#pragma once
/// @file contact_frame.hpp
/// Contact frames (normal, two tangents) that do not spin from step to step.
///
/// Rule: t1 = normalize(n × e), e the coordinate axis least aligned with n (lowest index on ties), and
/// t2 = n × t1, so (t1, t2, n) is right-handed and orthonormal. When a contact persists between steps (see
/// carry_tangent_frames), its previous t1 is re-projected onto the new tangent plane instead, so the
/// tangent rows of a sticking contact keep their directions.

#include "core/contact_point.hpp"

namespace softinv {

/// Sets c.tangent1 and c.tangent2 from c.normal (assumed unit) by the deterministic rule above.
void set_default_tangents(ContactPoint& c);

/// Sets c.tangent1 to previous_t1 made orthogonal to c.normal and normalised, and c.tangent2 = n × t1; falls
/// back to set_default_tangents when previous_t1 is (nearly) parallel to the normal (|t1 − (t1·n) n| < 0.1).
void carry_tangent(ContactPoint& c, const Vec3& previous_t1);

/// Gives each contact of `current` the re-orthonormalised tangent basis of the same contact in `previous`.
///
/// A previous contact is the same when it joins the same bodies (a.body and b.body), its a-point shares a
/// node with the current a-point and its b-point shares a node with the current b-point (rigid obstacles,
/// which have none, match each other), and its normal is within 45° of the current one. The same node and
/// triangle match first; otherwise (the closest feature moved to a neighbouring triangle) the candidate
/// with the most aligned normal is taken. Contacts without a match keep the default rule.
/// @param[in,out] current   this step's contacts, unit normals
/// @param[in]     previous  last step's contacts (with their final frames)
void carry_tangent_frames(ContactList& current, const ContactList& previous);

/// Holds last step's contacts: `track(contacts)` carries their frames and remembers the result.
class ContactTracker {
 public:
  /// Applies carry_tangent_frames against the previous call's contacts, stores and returns the result.
  const ContactList& track(ContactList contacts);
  /// Forgets the previous contacts (after a reset of the scene).
  void clear() { previous_.clear(); }
  [[nodiscard]] const ContactList& previous() const { return previous_; }

 private:
  ContactList previous_;
};

}  // namespace softinv
