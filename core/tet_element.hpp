#pragma once
/// @file tet_element.hpp
/// One linear tetrahedron: rest data, polar rotation, co-rotational and small-strain forces, element stiffness.
///
/// Co-rotational model: with F = Ds Dm⁻¹ = R S (polar decomposition, R a rotation), the element energy is
/// ½ uᵀ K₀ u with u = Rᵀ x − X (the corotated displacement); the force f = −R K₀ u is its exact gradient
/// (σ is a polynomial of the symmetric S, so the rotation variation contributes tr(Ω σ S) = 0).

#include <array>

#include <Eigen/Geometry>

#include "core/types.hpp"

namespace softinv {

/// Lamé parameters from Young's modulus E (kPa) and Poisson ratio ν; λ = Eν/((1+ν)(1−2ν)), μ = E/(2(1+ν)).
struct Lame {
  double lambda;
  double mu;
};
Lame lame_from_young_poisson(double young, double poisson);

using Mat12 = Eigen::Matrix<double, 12, 12>;
using Vec12 = Eigen::Matrix<double, 12, 1>;

/// Rest-state data of one tetrahedron.
struct TetRest {
  std::array<Vec3, 4> grad;  ///< shape-function gradients ∇Nᵢ, 1/mm
  Mat3 dm_inv;               ///< Dm⁻¹ with Dm = [X₁−X₀, X₂−X₀, X₃−X₀]
  double volume = 0.0;       ///< rest volume, mm³ (> 0)
};

/// @param[in] X  the four rest positions, mm; must have positive volume (checked by the caller)
TetRest make_tet_rest(const std::array<Vec3, 4>& X);

/// Rotation of the polar decomposition F = R S (the rotation maximising tr(Rᵀ F)): Newton's method from the
/// warm start `q`, or, where that start is out of its reach, the iteration of Müller et al. (2016) then
/// Newton; the SVD where neither ends at the maximum. `q` is the previous estimate and is updated.
/// @param[in]     F  deformation gradient
/// @param[in,out] q  unit quaternion, warm start
/// @param[in]     max_iterations  of Müller's iteration (Newton takes at most 8 steps, then 4 after Müller)
Mat3 polar_rotation(const Mat3& F, Eigen::Quaterniond& q, int max_iterations = 30);

/// Element internal force and energy in the corotated frame given by R (R = I for the linear model).
/// @param[in]  rest  rest data
/// @param[in]  X     rest positions (4), mm
/// @param[in]  x     current positions (4), mm
/// @param[in]  R     element rotation
/// @param[in]  lame  Lamé parameters, kPa
/// @param[out] f     (12) forces on the 4 nodes, mN
/// @return elastic energy, mN·mm
double tet_force(const TetRest& rest, const std::array<Vec3, 4>& X, const std::array<Vec3, 4>& x, const Mat3& R,
                 const Lame& lame, Vec12& f);

/// Small-strain stiffness K₀ (12 × 12) of the element, in the rest frame.
Mat12 tet_linear_stiffness(const TetRest& rest, const Lame& lame);

/// The stiffness SOFA uses for co-rotational elements, R K₀ Rᵀ (symmetric positive semi-definite; exact at
/// stress-free configurations, it drops the rotation-derivative term elsewhere).
Mat12 tet_corotated_stiffness(const TetRest& rest, const Mat3& R, const Lame& lame);

/// The exact tangent −∂f/∂x of the co-rotational force, rotation derivative included (may be indefinite).
Mat12 tet_exact_stiffness(const TetRest& rest, const std::array<Vec3, 4>& X, const std::array<Vec3, 4>& x,
                          const Mat3& R, const Lame& lame);

/// Deformation gradient F = Ds Dm⁻¹.
Mat3 deformation_gradient(const TetRest& rest, const std::array<Vec3, 4>& x);

}  // namespace softinv
