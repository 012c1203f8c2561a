/// @file stl_reader.cpp
#include "core/stl_reader.hpp"

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "core/errors.hpp"
#include "core/parse_cursor.hpp"

namespace softinv {

namespace {

constexpr std::size_t kHeaderBytes = 80;
constexpr std::size_t kTriangleBytes = 50;  // normal, three vertices (float32 × 12), attribute (uint16)

/// Merges vertices with bit-identical coordinates.
class VertexWelder {
 public:
  int add(const std::array<double, 3>& x) {
    const Key key{std::bit_cast<std::uint64_t>(x[0] + 0.0), std::bit_cast<std::uint64_t>(x[1] + 0.0),
                  std::bit_cast<std::uint64_t>(x[2] + 0.0)};  // + 0.0 merges −0 and +0
    const auto [it, inserted] = index_.emplace(key, static_cast<int>(coords_.size() / 3));
    if (inserted) coords_.insert(coords_.end(), x.begin(), x.end());
    return it->second;
  }
  [[nodiscard]] Eigen::MatrixX3d vertices() const {
    return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
        coords_.data(), static_cast<Index>(coords_.size() / 3), 3);
  }

 private:
  using Key = std::array<std::uint64_t, 3>;
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      return std::hash<std::uint64_t>{}(k[0] ^ (k[1] * 0x9E3779B97F4A7C15ULL) ^ (k[2] * 0xC2B2AE3D27D4EB4FULL));
    }
  };
  std::unordered_map<Key, int, KeyHash> index_;
  std::vector<double> coords_;
};

TriangleMesh make_mesh(const VertexWelder& welder, const std::vector<std::array<int, 3>>& faces) {
  TriangleMesh mesh;
  mesh.V = welder.vertices();
  mesh.F.resize(static_cast<Index>(faces.size()), 3);
  for (std::size_t i = 0; i < faces.size(); ++i) {
    for (int k = 0; k < 3; ++k) mesh.F(static_cast<Index>(i), k) = faces[i][k];
  }
  return mesh;
}

TriangleMesh parse_binary(std::string_view bytes, const std::string& file, std::uint32_t count) {
  ByteCursor in(bytes, file, kHeaderBytes + 4, ByteCursor::Endian::little);
  VertexWelder welder;
  std::vector<std::array<int, 3>> faces(count);
  for (auto& face : faces) {
    in.skip(12, "facet normal");
    for (int& corner : face) {
      std::array<double, 3> x{};
      for (double& xi : x) {
        xi = in.float32("vertex coordinate");
        if (!std::isfinite(xi)) in.fail("expected a finite vertex coordinate, got " + std::to_string(xi));
      }
      corner = welder.add(x);
    }
    in.skip(2, "attribute byte count");
  }
  return make_mesh(welder, faces);
}

TriangleMesh parse_ascii(std::string_view bytes, const std::string& file) {
  TextCursor t(bytes, file);
  VertexWelder welder;
  std::vector<std::array<int, 3>> faces;
  t.expect("solid");
  t.rest_of_line();  // solid name
  for (std::string_view token = t.require_token("facet or endsolid");; token = t.require_token("facet or endsolid")) {
    if (token == "endsolid") {
      t.rest_of_line();
      if (t.at_end()) break;
      t.expect("solid");
      t.rest_of_line();
      continue;
    }
    if (token != "facet") t.fail("expected 'facet' or 'endsolid', got '" + std::string(token.substr(0, 30)) + "'");
    t.expect("normal");
    for (int k = 0; k < 3; ++k) t.require_token("normal component");  // ignored: exporters write "nan" too
    t.expect("outer");
    t.expect("loop");
    std::array<int, 3> face{};
    for (int& corner : face) {
      t.expect("vertex");
      corner = welder.add({t.real("vertex x"), t.real("vertex y"), t.real("vertex z")});
    }
    t.expect("endloop");
    t.expect("endfacet");
    faces.push_back(face);
  }
  return make_mesh(welder, faces);
}

}  // namespace

TriangleMesh parse_stl(std::string_view bytes, const std::string& file) {
  if (bytes.size() >= kHeaderBytes + 4) {
    ByteCursor header(bytes, file, kHeaderBytes, ByteCursor::Endian::little);
    const std::uint32_t count = header.uint32("triangle count");
    if (bytes.size() - kHeaderBytes - 4 == static_cast<std::uint64_t>(count) * kTriangleBytes)
      return parse_binary(bytes, file, count);
    if (bytes.substr(0, 5) != "solid")
      throw ParseError(file, kHeaderBytes, "(byte offset) binary STL header says " + std::to_string(count) + " triangles (" +
                  std::to_string(kHeaderBytes + 4 + std::uint64_t{count} * kTriangleBytes) + " bytes), file has " +
                  std::to_string(bytes.size()) + " bytes, and it does not start with 'solid' (ASCII STL)");
  }
  return parse_ascii(bytes, file);
}

}  // namespace softinv
