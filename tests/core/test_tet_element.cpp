/// Element-level invariants and derivative checks of the co-rotational and linear tetrahedra.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <random>

#include "core/tet_element.hpp"

namespace softinv {
namespace tet_element_test {
namespace {

constexpr double kE = 500.0;
constexpr double kNu = 0.3;

std::array<Vec3, 4> regular_tet() {
  return {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(5, 8.66, 0), Vec3(5, 2.89, 8.16)};
}

/// A random tet; `flatness` < 1 squashes the fourth node toward the base (badly shaped, still positive).
std::array<Vec3, 4> random_tet(std::mt19937& rng, double flatness) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (;;) {
    std::array<Vec3, 4> X;
    for (auto& p : X) p = 10.0 * Vec3(u(rng), u(rng), u(rng));
    X[3] = X[0] + (X[3] - X[0]) * flatness;
    Mat3 dm;
    dm << X[1] - X[0], X[2] - X[0], X[3] - X[0];
    if (dm.determinant() > 1e-2 * std::pow(flatness, 1.0) * 100.0) return X;
  }
}

Mat3 random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

/// A random large rotation of a random homogeneous strain (entries of F − I up to `amplitude`) plus a
/// small nodal perturbation, kept un-inverted (det F ≥ 0.2): at an inversion the polar rotation jumps, so
/// the energy is not differentiable there (inverted elements are tested separately below). The strain,
/// not the displacement, is bounded, so a sliver is as strained as a well-shaped tet.
std::array<Vec3, 4> deform(const std::array<Vec3, 4>& X, std::mt19937& rng, double amplitude) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const TetRest rest = make_tet_rest(X);
  for (;;) {
    const Mat3 Q = random_rotation(rng);
    Mat3 G;
    for (int k = 0; k < 9; ++k) G(k / 3, k % 3) = 0.3 * amplitude * u(rng);
    std::array<Vec3, 4> x;
    for (int i = 0; i < 4; ++i) {
      const Vec3 noise(u(rng), u(rng), u(rng));
      x[i] = Q * ((Mat3::Identity() + G) * X[i] + 0.01 * amplitude * std::cbrt(rest.volume) * noise) + Vec3(3, -2, 1);
    }
    if (deformation_gradient(rest, x).determinant() >= 0.2) return x;
  }
}

double energy_at(const TetRest& rest, const std::array<Vec3, 4>& X, const std::array<Vec3, 4>& x, bool corotational) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  const Mat3 R = corotational ? polar_rotation(deformation_gradient(rest, x), q, 100) : Mat3::Identity();
  Vec12 f;
  return tet_force(rest, X, x, R, lame_from_young_poisson(kE, kNu), f);
}

Vec12 force_at(const TetRest& rest, const std::array<Vec3, 4>& X, const std::array<Vec3, 4>& x, bool corotational) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  const Mat3 R = corotational ? polar_rotation(deformation_gradient(rest, x), q, 100) : Mat3::Identity();
  Vec12 f;
  tet_force(rest, X, x, R, lame_from_young_poisson(kE, kNu), f);
  return f;
}

/// Smallest altitude of a tet: 3 V / (largest face area), mm.
double smallest_altitude(const std::array<Vec3, 4>& X) {
  double largest_face = 0.0;
  for (int skip = 0; skip < 4; ++skip) {
    std::array<Vec3, 3> f;
    for (int i = 0, j = 0; i < 4; ++i) {
      if (i != skip) f[static_cast<std::size_t>(j++)] = X[static_cast<std::size_t>(i)];
    }
    largest_face = std::max(largest_face, 0.5 * (f[1] - f[0]).cross(f[2] - f[0]).norm());
  }
  return 3.0 * make_tet_rest(X).volume / largest_face;
}

std::array<Vec3, 4> perturbed(std::array<Vec3, 4> x, int k, double h) {
  x[k / 3][k % 3] += h;
  return x;
}

struct Shape {
  double flatness;
  const char* name;
};

class TetDerivatives : public ::testing::TestWithParam<Shape> {};

TEST_P(TetDerivatives, ForceIsMinusEnergyGradient) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 20; ++trial) {
    const auto X = random_tet(rng, GetParam().flatness);
    const TetRest rest = make_tet_rest(X);
    const auto x = deform(X, rng, 1.0);
    for (bool corot : {false, true}) {
      const Vec12 f = force_at(rest, X, x, corot);
      // Central differences: truncation O(h² |f'''|) grows like (h / ℓ)² with ℓ the tet's smallest
      // altitude (a sliver's is ~1e-2 mm), round-off like eps·E/h: h = 1e-4 ℓ keeps both below 1e-7 |f|.
      const double h = 1e-4 * smallest_altitude(X);
      for (int k = 0; k < 12; ++k) {
        const double fd =
            -(energy_at(rest, X, perturbed(x, k, h), corot) - energy_at(rest, X, perturbed(x, k, -h), corot)) / (2 * h);
        EXPECT_NEAR(f[k], fd, 1e-6 * (f.norm() + 1e-12)) << GetParam().name << " trial " << trial << " dof " << k
                                                     << (corot ? " corotational" : " linear");
      }
    }
  }
}

TEST_P(TetDerivatives, ExactStiffnessIsMinusForceJacobian) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const auto X = random_tet(rng, GetParam().flatness);
    const TetRest rest = make_tet_rest(X);
    const auto x = deform(X, rng, 1.5);
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    const Mat3 R = polar_rotation(deformation_gradient(rest, x), q, 100);
    const Mat12 K = tet_exact_stiffness(rest, X, x, R, lame_from_young_poisson(kE, kNu));
    const double h = 1e-6;
    Mat12 fd;
    for (int k = 0; k < 12; ++k) {
      fd.col(k) = -(force_at(rest, X, perturbed(x, k, h), true) - force_at(rest, X, perturbed(x, k, -h), true)) / (2 * h);
    }
    // central differences of a smooth force: error O(h²·|f'''|) + O(eps·|f|/h), both ≲ 1e-7 relative.
    EXPECT_LT((K - fd).norm(), 1e-6 * K.norm()) << GetParam().name << " trial " << trial;
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, TetDerivatives,
                         ::testing::Values(Shape{1.0, "well-shaped"}, Shape{0.05, "flat (sliver)"}),
                         [](const auto& p) { return p.param.flatness == 1.0 ? "Well" : "Sliver"; });

TEST(TetElement, RigidMotionOfDeformedTetKeepsEnergyAndRotatesForces) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const auto X = random_tet(rng, 1.0);
    const TetRest rest = make_tet_rest(X);
    const auto x = deform(X, rng, 1.0);
    const Mat3 Q = random_rotation(rng);
    const Vec3 t(5, -7, 11);
    std::array<Vec3, 4> y;
    for (int i = 0; i < 4; ++i) y[i] = Q * x[i] + t;
    const double e0 = energy_at(rest, X, x, true);
    EXPECT_NEAR(energy_at(rest, X, y, true), e0, 1e-10 * e0);
    const Vec12 fx = force_at(rest, X, x, true);
    const Vec12 fy = force_at(rest, X, y, true);
    for (int i = 0; i < 4; ++i) {
      EXPECT_LT((fy.segment<3>(3 * i) - Q * fx.segment<3>(3 * i)).norm(), 1e-9 * fx.norm());
    }
    // Internal forces of one element sum to zero (translation invariance) and carry no net torque.
    Vec3 net = Vec3::Zero();
    Vec3 torque = Vec3::Zero();
    for (int i = 0; i < 4; ++i) {
      net += fx.segment<3>(3 * i);
      torque += x[i].cross(fx.segment<3>(3 * i));
    }
    EXPECT_LT(net.norm(), 1e-11 * fx.norm() * 10);
    EXPECT_LT(torque.norm(), 1e-9 * fx.norm() * 20.0);
  }
}

TEST(TetElement, RigidlyRotatedRestHasZeroForceAndSofaTangentIsExact) {
  std::mt19937 rng(11);
  const auto X = regular_tet();
  const TetRest rest = make_tet_rest(X);
  const Mat3 Q = random_rotation(rng);
  std::array<Vec3, 4> x;
  for (int i = 0; i < 4; ++i) x[i] = Q * X[i] + Vec3(1, 2, 3);
  const Vec12 f = force_at(rest, X, x, true);
  EXPECT_LT(f.norm(), 1e-9 * kE);
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  const Mat3 R = polar_rotation(deformation_gradient(rest, x), q, 100);
  EXPECT_LT((R - Q).norm(), 1e-12);
  const Lame lame = lame_from_young_poisson(kE, kNu);
  const Mat12 K_exact = tet_exact_stiffness(rest, X, x, R, lame);
  const Mat12 K_sofa = tet_corotated_stiffness(rest, R, lame);
  EXPECT_LT((K_exact - K_sofa).norm(), 1e-10 * K_sofa.norm());
}

TEST(TetElement, LinearStiffnessAnnihilatesRigidModesAndIsPsd) {
  const auto X = regular_tet();
  const TetRest rest = make_tet_rest(X);
  const Mat12 K = tet_linear_stiffness(rest, lame_from_young_poisson(kE, kNu));
  EXPECT_LT((K - K.transpose()).norm(), 1e-12 * K.norm());
  for (int axis = 0; axis < 3; ++axis) {
    Vec12 translation = Vec12::Zero();
    Vec12 rotation;
    for (int i = 0; i < 4; ++i) {
      translation[3 * i + axis] = 1.0;
      rotation.segment<3>(3 * i) = Vec3::Unit(axis).cross(X[i]);
    }
    EXPECT_LT((K * translation).norm(), 1e-10 * K.norm());
    EXPECT_LT((K * rotation).norm(), 1e-10 * K.norm() * 10.0);
  }
  Eigen::SelfAdjointEigenSolver<Mat12> eig(K);
  EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-10 * K.norm());
  // exactly six zero eigenvalues (the rigid modes), six positive ones
  EXPECT_GT(eig.eigenvalues()[6], 1e-6 * K.norm());
}

/// The polar rotation U Vᵀ of F = U Σ Vᵀ is reached from warm starts near it (Newton alone), farther (0.3
/// rad) and out of Newton's reach (2.5 rad, and the identity for a rotated F: Müller's iteration, then
/// Newton). Stretches σ in [0.5, 2]: the polar factor's condition number is at most 1 / min(σᵢ + σⱼ) = 1, so
/// the error is that of forming F and R, a few hundred eps (1e-13) at most.
TEST(TetElement, PolarRotationMatchesSvdFromNearAndFarWarmStarts) {
  constexpr double kTol = 1e-13;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> stretch(0.5, 2.0);
  std::normal_distribution<double> n;
  for (int trial = 0; trial < 50; ++trial) {
    const Mat3 R = random_rotation(rng);
    const Mat3 V = random_rotation(rng);
    const Mat3 F = R * V * Vec3(stretch(rng), stretch(rng), stretch(rng)).asDiagonal() * V.transpose();
    const Vec3 axis = Vec3(n(rng), n(rng), n(rng)).normalized();
    for (const double offset : {0.0, 1e-3, 0.3, 2.5}) {
      Eigen::Quaterniond q(Mat3(R * Eigen::AngleAxisd(offset, axis).toRotationMatrix()));
      EXPECT_LT((polar_rotation(F, q) - R).norm(), kTol)
          << "trial " << trial << ", warm start " << offset << " rad off";
      EXPECT_LT((q.toRotationMatrix() - R).norm(), kTol) << "the warm start is updated to the result";
    }
    Eigen::Quaterniond identity = Eigen::Quaterniond::Identity();
    EXPECT_LT((polar_rotation(F, identity) - R).norm(), kTol) << "trial " << trial << ", from the identity";
  }
}

TEST(TetElement, PolarRotationOfInvertedTetIsStillARotation) {
  const auto X = regular_tet();
  const TetRest rest = make_tet_rest(X);
  auto x = X;
  x[3].z() = -x[3].z();  // inverted
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  const Mat3 R = polar_rotation(deformation_gradient(rest, x), q, 100);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), 1e-12);
  Vec12 f;
  tet_force(rest, X, x, R, lame_from_young_poisson(kE, kNu), f);
  EXPECT_TRUE(f.allFinite());
}

}  // namespace
}  // namespace tet_element_test
}  // namespace softinv
