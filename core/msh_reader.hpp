#pragma once
/// @file msh_reader.hpp
/// Gmsh MSH reader, ASCII versions 2.2 and 4.1: tetrahedra with their physical group as region.

#include <string>
#include <string_view>

#include "core/mesh.hpp"

namespace softinv {

/// Parses a Gmsh ASCII mesh held in memory. Keeps the 4-node tetrahedra (element type 4) and ignores other
/// elements; region is the tetrahedron's physical tag (2.2: first tag; 4.1: first physical tag of its
/// volume entity), 0 when it has none. Node tags may be sparse: nodes are renumbered 0..#V−1 in file order.
/// Unknown sections are skipped. Tetrahedra are returned as in the file; surface is left empty.
/// @param[in] bytes  the file's content
/// @param[in] file   a name for the content in error messages
/// @throws ParseError  naming file and line, for binary MSH, other versions, or any malformation
TetMesh parse_msh(std::string_view bytes, const std::string& file);

}  // namespace softinv
