/// @file test_multifrontal_plan.cpp
/// gpu-multifrontal's host half, without a device: the plan's tables (every entry of A placed once, children
/// nested in their parents, levels ordered) and the sequential reference of its numeric phases against
/// cpu-ref. The device kernels are tested against cpu-ref through the backend (test_gpu_backends.cpp).
/// CUDA builds only: the plan is compiled with the GPU backends.

#include <gtest/gtest.h>

#ifdef SOFTINV_HAVE_CUDA

#include <limits>
#include <set>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "core/mesh_generation.hpp"
#include "gpu/multifrontal_plan.hpp"
#include "tests/gpu/gpu_test_support.hpp"

namespace softinv::gpu_test {
namespace multifrontal_plan_test {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
/// Two Cholesky factorisations of different orderings agree to about cond(A)·eps; cond(A) ≤ ~1e5 here
/// (as test_gpu_backends.cpp's kEquivalenceTol).
constexpr double kEquivalenceTol = 4.0e6 * kEps;

std::vector<Body> bodies() {
  std::vector<Body> all;
  if (auto trunk = shared_body("trunk")) all.push_back(std::move(*trunk));
  all.push_back(box_body(8, 3, 3, 5.0));
  all.push_back(box_body(20, 6, 6, 3.0));  // its top front has 450 rows: the device's library path
  return all;
}

TEST(MultifrontalPlan, TablesPlaceEveryEntryOnceAndNestChildren) {
  for (const Body& body : bodies()) {
    SCOPED_TRACE(body.name);
    const gpu::MultifrontalPlan plan = gpu::make_multifrontal_plan(body.A);
    const Index n = body.A.rows();
    ASSERT_EQ(plan.n, n);
    // tril(P A Pᵀ) holds the diagonal and half of the other entries of the symmetric A.
    EXPECT_EQ(static_cast<Index>(plan.entry_source.size()), (body.A.nonZeros() + n) / 2);
    std::int64_t factor_size = 0;
    std::set<std::pair<std::int32_t, std::int32_t>> placed;  // (front, target)
    std::vector<int> level_of(plan.fronts.size(), -1);
    for (std::size_t l = 0; l < plan.levels.size(); ++l)
      for (const std::int32_t s : plan.levels[l]) level_of[static_cast<std::size_t>(s)] = static_cast<int>(l);
    for (std::size_t s = 0; s < plan.fronts.size(); ++s) {
      const gpu::MultifrontalFront& f = plan.fronts[s];
      factor_size += static_cast<std::int64_t>(f.rows) * f.cols;
      ASSERT_GE(level_of[s], 0) << "front " << s << " is in no level";
      for (std::int32_t e = f.entry_begin; e < f.entry_end; ++e) {
        const std::int32_t t = plan.entry_target[static_cast<std::size_t>(e)];
        EXPECT_GE(t % f.rows, t / f.rows) << "an entry above the diagonal of front " << s;
        EXPECT_TRUE(placed.emplace(static_cast<std::int32_t>(s), t).second) << "two entries in one place";
      }
      for (std::int32_t k = f.child_begin; k < f.child_end; ++k) {
        const auto c = static_cast<std::size_t>(plan.children[static_cast<std::size_t>(k)]);
        const gpu::MultifrontalFront& fc = plan.fronts[c];
        EXPECT_LT(level_of[c], level_of[s]);
        for (std::int32_t r = 1; r < fc.rows - fc.cols; ++r)  // increasing, inside the parent's rows
          EXPECT_LT(plan.parent_rows[static_cast<std::size_t>(fc.map_offset + r - 1)],
                    plan.parent_rows[static_cast<std::size_t>(fc.map_offset + r)]);
        if (fc.rows > fc.cols) {
          EXPECT_LT(plan.parent_rows[static_cast<std::size_t>(fc.map_offset + fc.rows - fc.cols - 1)],
                    f.rows);
        }
      }
    }
    EXPECT_EQ(factor_size, plan.factor_size);
  }
}

TEST(MultifrontalPlan, ReferenceFactorSolvesLikeCpuRef) {
  std::uint64_t seed = 31;
  for (const Body& body : bodies())
    for (const auto ordering :
         {gpu::MultifrontalOrdering::ShortestCriticalPath, gpu::MultifrontalOrdering::LeastFill}) {
      SCOPED_TRACE(body.name +
                   (ordering == gpu::MultifrontalOrdering::LeastFill ? ", least fill" : ", shortest path"));
      const Index n = body.A.rows();
      const gpu::MultifrontalPlan plan = gpu::make_multifrontal_plan(body.A, ordering);
      std::vector<double> L;
      ASSERT_EQ(gpu::reference_factorize(plan, body.A.valuePtr(), L), n);
      const SparseRowMatrix H = random_rows(body.mesh, 40, ++seed, body.fixed);
      auto reference = make_backend(BackendKind::CpuRef);
      reference->analyze(body.A);
      const Result expected = run_step(*reference, body.A, H, static_cast<unsigned>(seed));
      // Free motion: x = Pᵀ L⁻ᵀ L⁻¹ P b, with run_step's right-hand side.
      const Eigen::VectorXd b = random_vectors(n, H.rows(), static_cast<unsigned>(seed)).first;
      Eigen::VectorXd y(n);
      for (Index i = 0; i < n; ++i) y[i] = b[plan.perm[static_cast<std::size_t>(i)]];
      gpu::reference_forward(plan, L, y.data(), 1);
      gpu::reference_backward(plan, L, y.data());
      Eigen::VectorXd x(n);
      for (Index i = 0; i < n; ++i) x[plan.perm[static_cast<std::size_t>(i)]] = y[i];
      EXPECT_LT(relative_error(x, expected.free_motion), kEquivalenceTol);
      // W = Zᵀ Z, Z = L⁻¹ P Hᵀ.
      Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(n, H.rows());
      for (Index r = 0; r < H.outerSize(); ++r)
        for (SparseRowMatrix::InnerIterator it(H, r); it; ++it)
          Z(plan.perm_inv[static_cast<std::size_t>(it.col())], r) = it.value();
      gpu::reference_forward(plan, L, Z.data(), H.rows());
      EXPECT_LT(relative_error(Z.transpose() * Z, expected.W), kEquivalenceTol);
    }
}

/// The generated trunk (a slender, tapered body, its base fixed): AMD fills it less than METIS (measured:
/// 78,750 entries of L against 97,074) but orders it as a chain of single fronts (21 levels against 7), whose
/// latencies add up on the device; the shortest-critical-path ordering takes METIS's tree there, and each
/// cost's height is its plan's number of levels.
TEST(MultifrontalPlan, ShortestCriticalPathOrderingShortensASlenderBodysTree) {
  Body body;
  body.name = "generated trunk";
  body.mesh = generate_mesh_scaled(TrunkParams{}, 1.0).mesh;
  body.fixed = nodes_in_box(body.mesh.V, Vec3(-20, -20, 0), Vec3(20, 20, 20));
  body.A = rest_system_matrix(body.mesh, RestSystemParams{}, body.fixed);
  const gpu::MultifrontalPlan fill = gpu::make_multifrontal_plan(body.A);  // LeastFill, the default
  const gpu::MultifrontalPlan fast =
      gpu::make_multifrontal_plan(body.A, gpu::MultifrontalOrdering::ShortestCriticalPath);
  EXPECT_FALSE(fill.metis) << "AMD fills the trunk less";
  EXPECT_TRUE(fast.metis);
  EXPECT_EQ(static_cast<std::size_t>(fill.cost.levels), fill.levels.size());
  EXPECT_EQ(static_cast<std::size_t>(fast.cost.levels), fast.levels.size());
  EXPECT_LT(2 * fast.levels.size(), fill.levels.size());
  EXPECT_LT(fast.cost.critical_panels, fill.cost.critical_panels);
  EXPECT_GT(fast.cost.flops, fill.cost.flops);  // the price of the shorter path
}

TEST(MultifrontalPlan, ReferenceFactorReportsTheFirstBadPivot) {
  const Body body = box_body(4, 2, 2, 5.0);
  const SparseMatrix negated = -body.A;
  const gpu::MultifrontalPlan plan = gpu::make_multifrontal_plan(negated);
  std::vector<double> L;
  EXPECT_LT(gpu::reference_factorize(plan, negated.valuePtr(), L), plan.n);
}

TEST(MultifrontalPlan, RefusesANonSquareMatrix) {
  EXPECT_THROW(gpu::make_multifrontal_plan(SparseMatrix(3, 4)), InvalidArgument);
}

}  // namespace
}  // namespace multifrontal_plan_test
}  // namespace softinv::gpu_test

#endif  // SOFTINV_HAVE_CUDA
