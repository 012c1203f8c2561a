#pragma once
/// @file vtk_cell_type.hpp
/// The VTK cell type softinv reads and writes (legacy .vtk files, core/vtk_reader.hpp; VTU frames,
/// core/vtu_writer.hpp): the same number in both formats (VTK's vtkCellType.h).

namespace softinv {

inline constexpr int kVtkTetraCellType = 10;  ///< VTK_TETRA: a linear tetrahedron, 4 nodes

}  // namespace softinv
