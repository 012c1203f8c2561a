/// @file test_multifrontal_factor.cpp
/// The cpu backend's multifrontal numeric factorisation against CHOLMOD's own (cholmod_super_numeric) on
/// the same symbolic analysis: the same L to rounding, the same bits on one thread and in a team, the same
/// failing column on an indefinite matrix.

#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <cholmod.h>

#include "core/errors.hpp"
#include "cpu/cholmod_settings.hpp"
#include "cpu/cholmod_view.hpp"
#include "cpu/multifrontal_factor.hpp"
#include "cpu/permuted_lower_triangle.hpp"
#include "tests/cpu/cpu_test_support.hpp"

namespace softinv {
namespace multifrontal_factor_test {
namespace {

using test::box_body;

constexpr double kEps = 2.220446049250313e-16;
// Both are backward-stable Cholesky factorisations summing in different orders; an entry of L then moves by
// about cond(A)·eps relative to max |L| (Sun's perturbation bound). These rest system matrices have
// cond(A) ≲ 1e5, hence 1e5·eps ≈ 2e-11 with a factor 10 of room; a wrong row map or a dropped child update
// gives errors of O(1).
constexpr double kFactorTol = 1e6 * kEps;

/// A CHOLMOD session with the cpu backend's settings (METIS), and A's symbolic factor and lower triangle.
class Symbolic {
 public:
  explicit Symbolic(const SparseMatrix& A, int supernodal = CHOLMOD_SUPERNODAL) {
    cholmod_start(&c_);
    cpu::configure_cpu_common(c_, cpu::CholmodOrdering::Metis);  // the backend's supernodes
    c_.supernodal = supernodal;
    view_ = cpu::symmetric_lower_view(A);
    L_ = cholmod_analyze(&view_, &c_);
    lower_.analyze(A, static_cast<const int*>(L_->Perm));
    lower_.gather(A);
  }
  ~Symbolic() {
    cholmod_free_factor(&L_, &c_);
    cholmod_finish(&c_);
  }
  Symbolic(const Symbolic&) = delete;
  Symbolic& operator=(const Symbolic&) = delete;

  /// A fresh copy of the symbolic factor (the caller frees it with free()).
  cholmod_factor* copy() { return cholmod_copy_factor(L_, &c_); }
  void free(cholmod_factor* L) { cholmod_free_factor(&L, &c_); }
  /// CHOLMOD's numeric factorisation into L; returns L->minor.
  Index cholmod_numeric(cholmod_factor* L) {
    double no_shift[2] = {0.0, 0.0};
    cholmod_super_numeric(lower_.get(), nullptr, no_shift, L, &c_);
    return static_cast<Index>(L->minor);
  }
  void analyze(cpu::MultifrontalFactor& mf) {
    mf.analyze(*L_, lower_.col_start(), lower_.row_index(), lower_.source());
  }
  cholmod_common& common() { return c_; }
  [[nodiscard]] const int* perm() const { return static_cast<const int*>(L_->Perm); }

 private:
  cholmod_common c_{};
  cholmod_sparse view_{};
  cholmod_factor* L_ = nullptr;
  cpu::PermutedLowerTriangle lower_;
};

/// The lower triangle of every supernode's block of L.x (the diagonal block's upper part is not L's).
std::vector<double> lower_entries(const cholmod_factor& L) {
  const int* super = static_cast<const int*>(L.super);
  const int* pi = static_cast<const int*>(L.pi);
  const int* px = static_cast<const int*>(L.px);
  const double* x = static_cast<const double*>(L.x);
  std::vector<double> v;
  for (std::size_t s = 0; s < L.nsuper; ++s) {
    const int cols = super[s + 1] - super[s], rows = pi[s + 1] - pi[s];
    for (int j = 0; j < cols; ++j)
      for (int i = j; i < rows; ++i) v.push_back(x[px[s] + i + j * rows]);
  }
  return v;
}

double max_relative_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double diff = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    diff = std::max(diff, std::abs(a[k] - b[k]));
    scale = std::max(scale, std::abs(b[k]));
  }
  return diff / scale;
}

std::vector<test::TestBody> bodies() {
  std::vector<test::TestBody> v;
  v.push_back(box_body(60, 12, 12, 3));
  v.push_back(box_body(30, 30, 10, 2.5));
  test::TestBody cup;
  cup.name = "cup";
  cup.mesh = generate_mesh(CupParams{}, CupParams::default_size);
  cup.fixed = nodes_below_plane(cup.mesh.V, Vec3::UnitZ(), 0.0, 1e-9);
  cup.A = rest_system_matrix(cup.mesh, RestSystemParams{}, cup.fixed);
  v.push_back(std::move(cup));
  return v;
}

TEST(MultifrontalFactor, IsEquivalentToCholmodNumeric) {
  for (const auto& body : bodies()) {
    Symbolic symbolic(body.A);
    cholmod_factor* reference = symbolic.copy();
    cholmod_factor* multifrontal = symbolic.copy();
    ASSERT_EQ(symbolic.cholmod_numeric(reference), body.A.rows()) << body.name;
    cpu::MultifrontalFactor mf;
    symbolic.analyze(mf);
    EXPECT_GT(mf.flops(), 0.0);
    for (int repeat = 0; repeat < 2; ++repeat) {  // the second call reuses L.x and the tree
      EXPECT_EQ(mf.factorize(body.A.valuePtr(), *multifrontal, symbolic.common()), body.A.rows())
          << body.name;
      EXPECT_EQ(multifrontal->minor, static_cast<size_t>(body.A.rows()));
      EXPECT_LT(max_relative_difference(lower_entries(*multifrontal), lower_entries(*reference)), kFactorTol)
          << body.name << " (" << body.A.rows() << " DoFs, " << reference->nsuper << " supernodes)";
    }
    symbolic.free(reference);
    symbolic.free(multifrontal);
  }
}

TEST(MultifrontalFactor, SameBitsOnOneThreadAsInATeam) {
  const auto body = box_body(60, 20, 12, 2.5);  // large enough for several subtrees of tasks
  Symbolic symbolic(body.A);
  cholmod_factor* alone = symbolic.copy();
  cholmod_factor* team = symbolic.copy();
  cpu::MultifrontalFactor mf;
  symbolic.analyze(mf);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  mf.factorize(body.A.valuePtr(), *alone, symbolic.common());
  omp_set_num_threads(threads);
  for (int repeat = 0; repeat < 3; ++repeat) {
#pragma omp parallel num_threads(3)
#pragma omp single
    mf.factorize(body.A.valuePtr(), *team, symbolic.common());  // subtrees as tasks of this team
    EXPECT_EQ(lower_entries(*team), lower_entries(*alone)) << "repeat " << repeat;
  }
  symbolic.free(alone);
  symbolic.free(team);
}

TEST(MultifrontalFactor, ReportsTheColumnCholmodReportsOnAnIndefiniteMatrix) {
  auto body = box_body(40, 10, 10, 2.5);
  const Index dof = body.A.rows() / 2;
  body.A.coeffRef(dof, dof) = -body.A.coeff(dof, dof);  // the principal submatrix without it stays SPD
  Symbolic symbolic(body.A);
  cholmod_factor* reference = symbolic.copy();
  cholmod_factor* multifrontal = symbolic.copy();
  const Index expected = symbolic.cholmod_numeric(reference);
  ASSERT_LT(expected, body.A.rows());
  EXPECT_EQ(symbolic.perm()[expected], dof);
  cpu::MultifrontalFactor mf;
  symbolic.analyze(mf);
  EXPECT_EQ(mf.factorize(body.A.valuePtr(), *multifrontal, symbolic.common()), expected);
  EXPECT_EQ(multifrontal->minor, static_cast<size_t>(expected));
  symbolic.free(reference);
  symbolic.free(multifrontal);
}

TEST(MultifrontalFactor, RejectsASimplicialFactor) {
  const auto body = box_body(20, 10, 10, 5);
  Symbolic symbolic(body.A, CHOLMOD_SIMPLICIAL);
  cpu::MultifrontalFactor mf;
  EXPECT_THROW(symbolic.analyze(mf), InvalidArgument);
}

}  // namespace
}  // namespace multifrontal_factor_test
}  // namespace softinv
