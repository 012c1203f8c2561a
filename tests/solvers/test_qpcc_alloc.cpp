/// @file test_qpcc_alloc.cpp
/// A warm QPCC solve of a problem of unchanged size allocates nothing (issue 4), the friction variant too. This file replaces the
/// C allocator entry points of the test executable (malloc, calloc, realloc, the aligned ones: Eigen's
/// and operator new's heap memory all comes from them) by counting wrappers around glibc's; counting
/// is armed only around the solves under test. Under AddressSanitizer, which owns malloc, the test is
/// skipped.

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "solvers/pivoting.hpp"
#include "solvers/random_qpcc.hpp"
#include "tests/sanitizer_build.hpp"

namespace qpcc_alloc_test {
namespace {
bool g_armed = false;
std::int64_t g_allocations = 0;
[[maybe_unused]] void count() {  // unused where the sanitizers own malloc
  if (g_armed) ++g_allocations;
}
}  // namespace
}  // namespace qpcc_alloc_test

#if !SOFTINV_ADDRESS_SANITIZER  // ASan owns malloc: no counting replacements there
extern "C" {
// glibc's own allocator entry points, which the counting replacements below forward to: reserved names by
// design, hence the NOLINTs.
// NOLINTBEGIN(bugprone-reserved-identifier,readability-identifier-naming)
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
// NOLINTEND(bugprone-reserved-identifier,readability-identifier-naming)

void* malloc(std::size_t size) {
  qpcc_alloc_test::count();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  qpcc_alloc_test::count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  qpcc_alloc_test::count();
  return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  qpcc_alloc_test::count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  qpcc_alloc_test::count();
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : 12;  // ENOMEM
}
}
#endif

namespace qpcc_alloc_test {
namespace {

using softinv::qpcc::Index;
using softinv::qpcc::Problem;

TEST(QpccAllocation, WarmSolveOfAnUnchangedSizeAllocatesNothing) {
  if (softinv::testing::kAddressSanitizer) GTEST_SKIP() << "AddressSanitizer owns malloc";
  {  // the counter itself works: an allocation while armed is seen
    void* (*volatile allocate)(std::size_t) = std::malloc;  // volatile: the call cannot be elided
    g_allocations = 0;
    g_armed = true;
    void* probe = allocate(64);
    g_armed = false;
    std::free(probe);
    ASSERT_GT(g_allocations, 0);
  }
  const softinv::qpcc::PivotingSolver solver;
  for (int k = 0; k < 2 * softinv::qpcc::kPaperShapeCount; ++k) {  // the benchmark's sizes, then with friction
    const softinv::qpcc::RandomProblemShape shape = softinv::qpcc::paper_shape(k % softinv::qpcc::kPaperShapeCount);
    Problem base = softinv::qpcc::random_problem(shape, 9000);
    if (k >= softinv::qpcc::kPaperShapeCount) base.friction_coefficient = 0.5;
    Problem p = base;
    softinv::qpcc::Workspace ws;
    softinv::qpcc::Result r;
    solver.solve(p, {}, ws, r);  // the first solve sizes the workspace
    ASSERT_EQ(r.status, softinv::qpcc::Status::solved);
    for (int step = 1; step <= 5; ++step) {  // the next time steps: δ_free drifts by about 1 %
      for (Index i = 0; i < p.delta_free.size(); ++i) {
        p.delta_free[i] = base.delta_free[i] * (1.0 + 0.01 * std::sin(0.1 * step + static_cast<double>(i)));
      }
      g_allocations = 0;
      g_armed = true;
      solver.solve(p, {}, ws, r);
      g_armed = false;
      const std::string where = std::to_string(3 * shape.n_contacts) + " contact variables" +
                                (p.has_friction() ? " with friction" : "") + ", step " + std::to_string(step);
      EXPECT_EQ(r.status, softinv::qpcc::Status::solved) << where;
      EXPECT_EQ(g_allocations, 0) << where;
    }
  }
}

}  // namespace
}  // namespace qpcc_alloc_test
