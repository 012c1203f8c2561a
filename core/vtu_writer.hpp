#pragma once
/// @file vtu_writer.hpp
/// VTK XML UnstructuredGrid (.vtu, ASCII) writer and a ParaView time series (.pvd) of such files.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/types.hpp"

namespace softinv {

/// A named array attached to the points or the cells of a .vtu file.
struct VtuArray {
  enum class Type { float64, int32 };
  std::string name;
  Eigen::MatrixXd values;  ///< (#points or #cells × #components); int32 values are rounded
  Type type = Type::float64;
};

/// Point and cell arrays of one .vtu file (e.g. "displacement", "velocity"; "region", "von_mises").
struct VtuFields {
  std::vector<VtuArray> point_data;  ///< each (#X × k)
  std::vector<VtuArray> cell_data;   ///< each (#T × k)
};

/// Writes a tetrahedral mesh and its arrays as a VTK XML UnstructuredGrid, ASCII, full double precision.
/// @param[in] path  the .vtu file (overwritten)
/// @param[in] X     (#X × 3) node positions, mm
/// @param[in] T     (#T × 4) tetrahedra, indices in [0, #X)
/// @param[in] fields  named arrays; names must be non-empty and free of '"', '<', '&'
/// @throws InvalidArgument  on a row-count mismatch, a bad index or a bad name ("expected X, got Y")
/// @throws Error  when the file cannot be written
void write_vtu(const std::filesystem::path& path, const Eigen::MatrixX3d& X, const Eigen::MatrixX4i& T,
               const VtuFields& fields = {});

/// A ParaView collection (.pvd) listing one .vtu file per time step; the .pvd is rewritten after each
/// step, so an interrupted run still opens.
class PvdWriter {
 public:
  /// @param[in] pvd_path  the .pvd file; step files go next to it as <stem>_<step>.vtu
  explicit PvdWriter(std::filesystem::path pvd_path);

  /// Writes the step's .vtu file and adds it to the collection.
  /// @param[in] time  s, finite and not less than the previous step's
  /// @return the path of the .vtu file written
  std::filesystem::path write_step(double time, const Eigen::MatrixX3d& X, const Eigen::MatrixX4i& T,
                                   const VtuFields& fields = {});

  [[nodiscard]] std::size_t num_steps() const { return steps_.size(); }

 private:
  void write_collection() const;

  std::filesystem::path pvd_path_;
  std::vector<std::pair<double, std::string>> steps_;  // time, file name relative to the .pvd
};

}  // namespace softinv
