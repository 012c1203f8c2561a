#include "core/tet_element.hpp"

#include <Eigen/Geometry>
#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>

namespace softinv {

Lame lame_from_young_poisson(double young, double poisson) {
  return {young * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson)), young / (2.0 * (1.0 + poisson))};
}

TetRest make_tet_rest(const std::array<Vec3, 4>& X) {
  TetRest rest;
  Mat3 dm;
  dm << X[1] - X[0], X[2] - X[0], X[3] - X[0];
  rest.volume = dm.determinant() / 6.0;
  rest.dm_inv = dm.inverse();
  // ∇N₁..₃ are the rows of Dm⁻¹; ∇N₀ = −Σ.
  for (int i = 0; i < 3; ++i) rest.grad[i + 1] = rest.dm_inv.row(i).transpose();
  rest.grad[0] = -(rest.grad[1] + rest.grad[2] + rest.grad[3]);
  return rest;
}

Mat3 deformation_gradient(const TetRest& rest, const std::array<Vec3, 4>& x) {
  Mat3 ds;
  ds << x[1] - x[0], x[2] - x[0], x[3] - x[0];
  return ds * rest.dm_inv;
}

namespace {

/// Newton's method on skew(Rᵀ A) = 0 from q: R ← R exp([ω]×) with (tr S · I − S) ω = axial(S − Sᵀ), S = Rᵀ A;
/// quadratic near the solution. Stops, returning true, once a step is below 1e-10 (the next would be below
/// round-off) or the residual below 1e-15; returns false, q holding its last iterate, where tr S · I − S is
/// not positive definite, a step is not small (≥ 0.5 rad: too far for Newton) or max_iterations pass.
bool newton_polar(const Mat3& A, Eigen::Quaterniond& q, int max_iterations) {
  for (int it = 0; it < max_iterations; ++it) {
    const Mat3 S = q.toRotationMatrix().transpose() * A;
    const Vec3 rhs(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1));
    if (rhs.norm() < 1e-15) return true;
    const Eigen::LLT<Mat3> llt(S.trace() * Mat3::Identity() - S);
    if (llt.info() != Eigen::Success) return false;
    const Vec3 w = llt.solve(rhs);
    const double angle = w.norm();
    if (!(angle < 0.5)) return false;  // only near the solution (inverted elements keep Müller's estimate)
    if (angle == 0.0) return true;
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(angle, Vec3(w / angle)));
    q.normalize();
    if (angle < 1e-10) return true;
  }
  return false;
}

/// Müller, Bender, Chentanez, Macklin: "A robust method to extract the rotational part of deformations";
/// linear convergence (about 20 iterations to 1e-14 on the trunk and cup), but from any warm start.
void muller_polar(const Mat3& A, Eigen::Quaterniond& q, int max_iterations) {
  for (int it = 0; it < max_iterations; ++it) {
    const Mat3 R = q.toRotationMatrix();
    const Vec3 omega_num = R.col(0).cross(A.col(0)) + R.col(1).cross(A.col(1)) + R.col(2).cross(A.col(2));
    const double denom = std::abs(R.col(0).dot(A.col(0)) + R.col(1).dot(A.col(1)) + R.col(2).dot(A.col(2)));
    const Vec3 omega = omega_num / (denom + 1e-12);
    const double w = omega.norm();
    if (w < 1e-14) break;
    q = Eigen::Quaterniond(Eigen::AngleAxisd(w, omega / w)) * q;
    q.normalize();
  }
}

}  // namespace

Mat3 polar_rotation(const Mat3& F, Eigen::Quaterniond& q, int max_iterations) {
  const double scale = F.norm();
  if (!(scale > 0.0) || !std::isfinite(scale)) return q.toRotationMatrix();
  const Mat3 A = F / scale;
  // The warm start (last step's rotation) is usually within Newton's reach: 2 to 4 steps. Where it is not,
  // Müller's iteration from the same warm start, then a Newton polish.
  const Eigen::Quaterniond warm = q;
  if (!newton_polar(A, q, 8)) {
    q = warm;
    muller_polar(A, q, max_iterations);
    newton_polar(A, q, 4);
  }
  // The polar rotation is the only stationary point of tr(Rᵀ F) where tr S · I − S is positive definite
  // (for det F > 0). A warm start far from it (a large rotation within one step) can end on another one:
  // then (or when the iteration has not converged) take it from the SVD, F = U Σ Vᵀ, R = U Vᵀ. An
  // inverted element (det F ≤ 0) keeps the warm-started estimate: its max-trace rotation is not unique,
  // and continuity in time is what lets it recover.
  const Mat3 S = q.toRotationMatrix().transpose() * A;
  const bool stationary = (S - S.transpose()).norm() <= 1e-12 * S.norm();
  const bool maximum = Eigen::LLT<Mat3>(S.trace() * Mat3::Identity() - S).info() == Eigen::Success;
  if (!(stationary && maximum) && A.determinant() > 0.0) {
    const Eigen::JacobiSVD<Mat3> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
    q = Eigen::Quaterniond(Mat3(svd.matrixU() * svd.matrixV().transpose()));
    q.normalize();
  }
  return q.toRotationMatrix();
}

namespace {

/// Linear stress σ = λ tr(ε) I + 2μ ε of the displacement gradient H (ε = sym H).
Mat3 linear_stress(const Mat3& H, const Lame& lame) {
  const Mat3 eps = 0.5 * (H + H.transpose());
  return lame.lambda * eps.trace() * Mat3::Identity() + 2.0 * lame.mu * eps;
}

Mat3 displacement_gradient(const TetRest& rest, const std::array<Vec3, 4>& u) {
  Mat3 H = Mat3::Zero();
  for (int i = 0; i < 4; ++i) H += u[i] * rest.grad[i].transpose();
  return H;
}

Mat3 skew(const Vec3& w) {
  Mat3 s;
  s << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return s;
}

}  // namespace

double tet_force(const TetRest& rest, const std::array<Vec3, 4>& X, const std::array<Vec3, 4>& x, const Mat3& R,
                 const Lame& lame, Vec12& f) {
  std::array<Vec3, 4> u;
  for (int i = 0; i < 4; ++i) u[i] = R.transpose() * x[i] - X[i];
  const Mat3 H = displacement_gradient(rest, u);
  const Mat3 sigma = linear_stress(H, lame);
  for (int i = 0; i < 4; ++i) f.segment<3>(3 * i) = -rest.volume * (R * (sigma * rest.grad[i]));
  const Mat3 eps = 0.5 * (H + H.transpose());
  return 0.5 * rest.volume * (sigma.array() * eps.array()).sum();
}

namespace {

/// K's block (i, j) = V (λ gᵢ gⱼᵀ + μ gⱼ gᵢᵀ + μ (gᵢ · gⱼ) I) for the gradients g (rest or rotated); block
/// (j, i) is its transpose.
Mat12 isotropic_stiffness(const std::array<Vec3, 4>& g, double volume, const Lame& lame) {
  const double l = volume * lame.lambda;
  const double m = volume * lame.mu;
  Mat12 K;
  for (int i = 0; i < 4; ++i) {
    for (int j = i; j < 4; ++j) {
      const double d = m * g[i].dot(g[j]);
      for (int c = 0; c < 3; ++c) {
        for (int r = 0; r < 3; ++r) {
          const double v = l * g[i][r] * g[j][c] + m * g[j][r] * g[i][c] + (r == c ? d : 0.0);
          K(3 * i + r, 3 * j + c) = v;
          K(3 * j + c, 3 * i + r) = v;
        }
      }
    }
  }
  return K;
}

}  // namespace

Mat12 tet_linear_stiffness(const TetRest& rest, const Lame& lame) {
  return isotropic_stiffness(rest.grad, rest.volume, lame);
}

Mat12 tet_corotated_stiffness(const TetRest& rest, const Mat3& R, const Lame& lame) {
  // R K₀ Rᵀ block by block: R (gᵢ gⱼᵀ) Rᵀ = (R gᵢ)(R gⱼ)ᵀ, R I Rᵀ = I and gᵢ · gⱼ = R gᵢ · R gⱼ, so it is K₀
  // of the rotated gradients (a third of the flops of rotating K₀'s 16 blocks).
  std::array<Vec3, 4> g;
  for (int i = 0; i < 4; ++i) g[i] = R * rest.grad[i];
  return isotropic_stiffness(g, rest.volume, lame);
}

Mat12 tet_exact_stiffness(const TetRest& rest, const std::array<Vec3, 4>& X, const std::array<Vec3, 4>& x,
                          const Mat3& R, const Lame& lame) {
  std::array<Vec3, 4> u;
  for (int i = 0; i < 4; ++i) u[i] = R.transpose() * x[i] - X[i];
  const Mat3 sigma = linear_stress(displacement_gradient(rest, u), lame);
  const Mat3 F = deformation_gradient(rest, x);
  const Mat3 S = R.transpose() * F;
  const Mat3 G = S.trace() * Mat3::Identity() - S;  // (tr S · I − S) ω = axial(Rᵀ dF − dFᵀ R)
  const Eigen::FullPivLU<Mat3> G_lu(G);
  Mat12 K;
  for (int k = 0; k < 12; ++k) {
    std::array<Vec3, 4> dx{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
    dx[k / 3][k % 3] = 1.0;
    const Mat3 dF = deformation_gradient(rest, dx);
    const Mat3 A = R.transpose() * dF - dF.transpose() * R;
    const Vec3 omega = G_lu.isInvertible() ? Vec3(G_lu.solve(Vec3(A(2, 1), A(0, 2), A(1, 0)))) : Vec3::Zero();
    const Mat3 dR = R * skew(omega);
    std::array<Vec3, 4> du;
    for (int i = 0; i < 4; ++i) du[i] = dR.transpose() * x[i] + R.transpose() * dx[i];
    const Mat3 dsigma = linear_stress(displacement_gradient(rest, du), lame);
    for (int i = 0; i < 4; ++i) {
      // f_i = −V R σ gᵢ  ⇒  K(:, k) = −df = V (dR σ + R dσ) gᵢ
      K.block<3, 1>(3 * i, k) = rest.volume * (dR * sigma + R * dsigma) * rest.grad[i];
    }
  }
  return K;
}

}  // namespace softinv
