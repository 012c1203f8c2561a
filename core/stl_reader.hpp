#pragma once
/// @file stl_reader.hpp
/// STL surface reader, ASCII and binary, with exact-duplicate vertices welded.

#include <string>
#include <string_view>

#include "core/mesh.hpp"

namespace softinv {

/// Parses an STL surface held in memory. The file is binary when its size is 84 + 50 · (triangle count in
/// its header); otherwise it must be ASCII ("solid ... endsolid", several solids allowed). Vertices with
/// bit-identical coordinates are merged, so F indexes shared vertices; facet normals are ignored, even
/// non-numeric ones (the vertex order gives the orientation).
/// @param[in] bytes  the file's content
/// @param[in] file   a name for the content in error messages
/// @return V (#V × 3) vertices, mm; F (#F × 3) triangles
/// @throws ParseError  naming file and line (ASCII) or byte offset (binary)
TriangleMesh parse_stl(std::string_view bytes, const std::string& file);

}  // namespace softinv
