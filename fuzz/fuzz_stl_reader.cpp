/// @file fuzz_stl_reader.cpp
/// libFuzzer target: parse_stl on arbitrary bytes either returns a surface whose indices are in range or
/// throws a ParseError; anything else (a crash, a sanitizer report, another exception) is a bug.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/errors.hpp"
#include "core/stl_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const softinv::TriangleMesh s =
        softinv::parse_stl(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.stl");
    if (s.F.size() > 0 && (s.F.minCoeff() < 0 || s.F.maxCoeff() >= s.V.rows())) std::abort();
    if (!s.V.allFinite()) std::abort();
  } catch (const softinv::ParseError&) {
  }
  return 0;
}
