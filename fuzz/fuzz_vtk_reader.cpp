/// @file fuzz_vtk_reader.cpp
/// libFuzzer target: parse_vtk on arbitrary bytes either returns a mesh whose indices are in range or
/// throws a ParseError; anything else (a crash, a sanitizer report, another exception) is a bug.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/errors.hpp"
#include "core/vtk_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const softinv::TetMesh mesh =
        softinv::parse_vtk(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.vtk");
    if (mesh.T.size() > 0 && (mesh.T.minCoeff() < 0 || mesh.T.maxCoeff() >= mesh.V.rows())) std::abort();
    if (mesh.region.size() != mesh.T.rows() || !mesh.V.allFinite()) std::abort();
    (void)softinv::boundary_surface(mesh.T);
    (void)softinv::find_bad_tets(mesh.V, mesh.T);
  } catch (const softinv::ParseError&) {
  }
  return 0;
}
