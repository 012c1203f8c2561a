/// @file test_qp_factor.cpp
/// The working set's QR (solvers/qp_factor.hpp): a working set built in a batch, whose H Z is computed
/// once at its end, is the one built column by column, and its invariants hold.

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include <Eigen/Core>

#include "solvers/qp_factor.hpp"

namespace qp_factor_test {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kEps = std::numeric_limits<double>::epsilon();

/// Seeded data larger than a warp: a (n × n) SPD Hessian and k dense normals, then `units` unit normals.
struct Data {
  MatrixXd H, A;
  Index units = 0;
};

Data random_data(Index n, Index k, Index units, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Data d;
  MatrixXd B(n, n);
  for (Index i = 0; i < B.size(); ++i) B.data()[i] = normal(rng);
  d.H = B * B.transpose() + MatrixXd::Identity(n, n);
  d.A.resize(n, k);
  for (Index i = 0; i < d.A.size(); ++i) d.A.data()[i] = normal(rng);
  d.units = units;
  return d;
}

/// Adds the columns of d.A, then the unit normals e_0 … e_(units−1); counts those taken.
Index add_all(const Data& d, softinv::qp::WorkingSetFactor& f) {
  Index taken = 0;
  for (Index j = 0; j < d.A.cols(); ++j) taken += f.add(d.A.col(j), 1e-12) ? 1 : 0;
  for (Index p = 0; p < d.units; ++p) taken += f.add_unit(p, 1e-12) ? 1 : 0;
  return taken;
}

TEST(WorkingSetFactor, BatchBuildIsEquivalentToColumnByColumn) {
  const Index n = 48;
  const Data d = random_data(n, 20, 6, 2026);
  softinv::qp::WorkingSetFactor one, batch;
  one.reset(d.H, false, n);
  batch.reset(d.H, false, n);
  const Index taken_one = add_all(d, one);
  batch.begin_batch();
  const Index taken_batch = add_all(d, batch);
  batch.end_batch(d.H);
  ASSERT_EQ(taken_one, 26);
  ASSERT_EQ(taken_batch, taken_one);
  ASSERT_EQ(batch.k(), one.k());
  // Q and R come from the same rotations: identical.
  EXPECT_EQ(MatrixXd(batch.Z()), MatrixXd(one.Z()));
  EXPECT_EQ(MatrixXd(batch.Y()), MatrixXd(one.Y()));
  EXPECT_EQ(MatrixXd(MatrixXd(batch.R())), MatrixXd(MatrixXd(one.R())));
  // H Z, computed at the end against rotated along: each entry a sum of n products of unit-norm Q columns
  // with H's rows, so both are within a few n eps ‖H‖ of the exact product.
  const double h = d.H.lpNorm<Eigen::Infinity>();
  const double tol = 8.0 * static_cast<double>(n) * kEps * h;
  const MatrixXd exact = d.H * MatrixXd(batch.Z());
  EXPECT_LE((MatrixXd(batch.HZ()) - exact).lpNorm<Eigen::Infinity>(), tol);
  EXPECT_LE((MatrixXd(one.HZ()) - exact).lpNorm<Eigen::Infinity>(), tol);
}

TEST(WorkingSetFactor, BatchBuildKeepsTheFactorsInvariants) {
  const Index n = 40;
  Data d = random_data(n, 12, 4, 7);
  d.A.col(5) = d.A.col(1) - 2.0 * d.A.col(3);  // dependent on the columns before it: left out
  softinv::qp::WorkingSetFactor f;
  f.reset(d.H, false, n);
  f.begin_batch();
  const Index taken = add_all(d, f);
  f.end_batch(d.H);
  ASSERT_EQ(taken, 15);
  ASSERT_EQ(f.k(), 15);
  const MatrixXd Q = (MatrixXd(n, n) << MatrixXd(f.Y()), MatrixXd(f.Z())).finished();
  const double tol = 8.0 * static_cast<double>(n) * kEps;
  EXPECT_LE((Q.transpose() * Q - MatrixXd::Identity(n, n)).lpNorm<Eigen::Infinity>(), tol);
  // The taken normals are Y R: the dense ones but column 5, then e_0 … e_3.
  MatrixXd taken_normals(n, 15);
  Index c = 0;
  for (Index j = 0; j < d.A.cols(); ++j) {
    if (j != 5) taken_normals.col(c++) = d.A.col(j);
  }
  for (Index p = 0; p < d.units; ++p) taken_normals.col(c++) = VectorXd::Unit(n, p);
  const MatrixXd YR = MatrixXd(f.Y()) * MatrixXd(MatrixXd(f.R()));
  EXPECT_LE((YR - taken_normals).lpNorm<Eigen::Infinity>(), tol * taken_normals.lpNorm<Eigen::Infinity>());
  EXPECT_LE((taken_normals.transpose() * MatrixXd(f.Z())).lpNorm<Eigen::Infinity>(),
            tol * taken_normals.lpNorm<Eigen::Infinity>());
  EXPECT_LE((MatrixXd(f.HZ()) - d.H * MatrixXd(f.Z())).lpNorm<Eigen::Infinity>(),
            tol * d.H.lpNorm<Eigen::Infinity>());
  // Removing a column after the batch updates H Z as before.
  f.remove(2, d.H);
  EXPECT_LE((MatrixXd(f.HZ()) - d.H * MatrixXd(f.Z())).lpNorm<Eigen::Infinity>(),
            tol * d.H.lpNorm<Eigen::Infinity>());
}

}  // namespace
}  // namespace qp_factor_test
