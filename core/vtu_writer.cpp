/// @file vtu_writer.cpp
#include "core/vtu_writer.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/errors.hpp"
#include "core/vtk_cell_type.hpp"

namespace softinv {

namespace {

void check_array(const VtuArray& a, Index rows, const char* where) {
  if (a.name.empty() || a.name.find_first_of("\"<>&") != std::string::npos)
    throw InvalidArgument(std::string("write_vtu: expected a non-empty ") + where +
                          " array name without '\"<>&', got '" + a.name + "'");
  if (a.values.rows() != rows || a.values.cols() < 1)
    throw InvalidArgument("write_vtu: " + std::string(where) + " array '" + a.name + "': expected " +
                          std::to_string(rows) + " rows and at least 1 column, got " + std::to_string(a.values.rows()) +
                          " × " + std::to_string(a.values.cols()));
}

void check_input(const Eigen::MatrixX3d& X, const Eigen::MatrixX4i& T, const VtuFields& fields) {
  if (T.size() > 0 && (T.minCoeff() < 0 || T.maxCoeff() >= X.rows()))
    throw InvalidArgument("write_vtu: expected node indices in [0, " + std::to_string(X.rows()) + "), got [" +
                          std::to_string(T.minCoeff()) + ", " + std::to_string(T.maxCoeff()) + "]");
  for (const VtuArray& a : fields.point_data) check_array(a, X.rows(), "point");
  for (const VtuArray& a : fields.cell_data) check_array(a, T.rows(), "cell");
}

/// Appends the shortest text that reads back to the same double.
void append_number(std::string& out, double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  out.append(buf, end);
  out += ' ';
}

void append_array(std::string& out, const VtuArray& a) {
  const bool ints = a.type == VtuArray::Type::int32;
  out += "        <DataArray type=\"" + std::string(ints ? "Int32" : "Float64") + "\" Name=\"" + a.name +
         "\" NumberOfComponents=\"" + std::to_string(a.values.cols()) + "\" format=\"ascii\">\n";
  for (Index i = 0; i < a.values.rows(); ++i) {
    for (Index k = 0; k < a.values.cols(); ++k) append_number(out, ints ? std::round(a.values(i, k)) : a.values(i, k));
    out += '\n';
  }
  out += "        </DataArray>\n";
}

void append_cells(std::string& out, const Eigen::MatrixX4i& T) {
  out += "      <Cells>\n        <DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
  for (Index t = 0; t < T.rows(); ++t) {
    for (int k = 0; k < 4; ++k) out += std::to_string(T(t, k)) + ' ';
    out += '\n';
  }
  out += "        </DataArray>\n        <DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
  for (Index t = 0; t < T.rows(); ++t) out += std::to_string(4 * (t + 1)) + '\n';
  out += "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (Index t = 0; t < T.rows(); ++t) out += std::to_string(kVtkTetraCellType) + '\n';
  out += "        </DataArray>\n      </Cells>\n";
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!file) throw Error("cannot write file " + path.string());
}

}  // namespace

void write_vtu(const std::filesystem::path& path, const Eigen::MatrixX3d& X, const Eigen::MatrixX4i& T,
               const VtuFields& fields) {
  check_input(X, T, fields);
  std::string out;
  out.reserve(static_cast<std::size_t>(64 * X.rows() + 48 * T.rows()));
  out += "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  out += "  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"" + std::to_string(X.rows()) + "\" NumberOfCells=\"" +
         std::to_string(T.rows()) + "\">\n";
  out += "      <Points>\n";
  append_array(out, {"positions", X, VtuArray::Type::float64});
  out += "      </Points>\n";
  append_cells(out, T);
  out += "      <PointData>\n";
  for (const VtuArray& a : fields.point_data) append_array(out, a);
  out += "      </PointData>\n      <CellData>\n";
  for (const VtuArray& a : fields.cell_data) append_array(out, a);
  out += "      </CellData>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  write_text(path, out);
}

PvdWriter::PvdWriter(std::filesystem::path pvd_path) : pvd_path_(std::move(pvd_path)) {
  if (pvd_path_.filename().empty())
    throw InvalidArgument("PvdWriter: expected a file path, got '" + pvd_path_.string() + "'");
}

std::filesystem::path PvdWriter::write_step(double time, const Eigen::MatrixX3d& X, const Eigen::MatrixX4i& T,
                                            const VtuFields& fields) {
  if (!std::isfinite(time) || (!steps_.empty() && time < steps_.back().first)) {
    std::ostringstream msg;
    msg << "PvdWriter: expected a finite time ≥ " << (steps_.empty() ? 0.0 : steps_.back().first) << " s, got "
        << time;
    throw InvalidArgument(msg.str());
  }
  char index[16];
  std::snprintf(index, sizeof(index), "_%06zu.vtu", steps_.size());
  const std::string name = pvd_path_.stem().string() + index;
  std::filesystem::path vtu = pvd_path_.parent_path() / name;
  write_vtu(vtu, X, T, fields);
  steps_.emplace_back(time, name);
  write_collection();
  return vtu;
}

void PvdWriter::write_collection() const {
  std::ostringstream out;
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "  <Collection>\n" << std::setprecision(17);
  for (const auto& [time, file] : steps_)
    out << "    <DataSet timestep=\"" << time << "\" group=\"\" part=\"0\" file=\"" << file << "\"/>\n";
  out << "  </Collection>\n</VTKFile>\n";
  write_text(pvd_path_, out.str());
}

}  // namespace softinv
