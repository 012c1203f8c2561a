#pragma once
/// @file types.hpp
/// Common linear-algebra types and the project's unit convention.
///
/// Units: one convention for the whole project, the one of the reference meshes and of SOFA's scenes:
/// length in mm, mass in kg, time in s. Derived: force kg·mm/s² (= 1 mN), pressure and Young's modulus
/// kg/(mm·s²) (= 1 kPa), density kg/mm³, gravity mm/s² (9810 on Earth). A mesh in SI simply uses SI
/// throughout: nothing in the code assumes mm, the convention is only how the shipped robots are written.

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace softinv {

using Index = Eigen::Index;
/// Column-major sparse matrix (CSC); the system matrices A and K are stored with both triangles.
using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
/// Row-major sparse matrix (CSR); constraint Jacobians H (#rows × #DoFs) are stored this way.
using SparseRowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// Standard gravity in the project's units, mm/s² (the shipped robots' |g|).
inline constexpr double kStandardGravity = 9810.0;

}  // namespace softinv
