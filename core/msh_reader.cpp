/// @file msh_reader.cpp
#include "core/msh_reader.hpp"

#include <array>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

#include "core/parse_cursor.hpp"

namespace softinv {

namespace {

constexpr int kMshTetra = 4;
constexpr std::int64_t kMaxCount = std::numeric_limits<int>::max();
constexpr std::int64_t kMaxTag = std::numeric_limits<std::int64_t>::max();
constexpr std::size_t kMinNodeBytes = 8;      // "t x y z\n": four tokens of at least 2 bytes
constexpr std::size_t kMinElementBytes = 6;   // at least three tokens

/// Nodes, tetrahedra and the physical tags of volume entities, as read so far.
struct MshContent {
  int major = 0;  // 2 or 4
  std::vector<double> coords;                     // 3 per node, file order
  std::unordered_map<std::int64_t, int> node_of;  // node tag -> row
  std::vector<std::array<int, 4>> tets;
  std::vector<int> region;
  std::unordered_map<std::int64_t, int> volume_physical;  // 4.1: volume entity tag -> first physical tag
};

void read_format(TextCursor& t, MshContent& c) {
  const std::string_view version = t.require_token("MSH version");
  if (version == "2.2" || version == "2.1" || version == "2") {
    c.major = 2;
  } else if (version == "4.1") {
    c.major = 4;
  } else {
    t.fail("expected MSH version 2.2 or 4.1, got '" + std::string(version.substr(0, 20)) + "'");
  }
  if (t.integer("file type", 0, 1) == 1) t.fail("binary MSH is not supported, expected an ASCII file (file type 0)");
  t.integer("data size", 1, 16);
  t.expect("$EndMeshFormat");
}

void add_node(TextCursor& t, MshContent& c, std::int64_t tag, const std::array<double, 3>& x) {
  const auto [it, inserted] = c.node_of.emplace(tag, static_cast<int>(c.coords.size() / 3));
  if (!inserted) t.fail("duplicate node tag " + std::to_string(tag));
  c.coords.insert(c.coords.end(), x.begin(), x.end());
}

int node_row(TextCursor& t, const MshContent& c, std::int64_t tag) {
  const auto it = c.node_of.find(tag);
  if (it == c.node_of.end()) t.fail("element references unknown node tag " + std::to_string(tag));
  return it->second;
}

std::array<double, 3> read_xyz(TextCursor& t) {
  return {t.real("node x"), t.real("node y"), t.real("node z")};
}

void read_nodes_v2(TextCursor& t, MshContent& c) {
  const std::int64_t n = t.integer("number of nodes", 0, kMaxCount);
  t.check_count(n, kMinNodeBytes, "node");
  c.coords.reserve(3 * static_cast<std::size_t>(n));
  c.node_of.reserve(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int64_t tag = t.integer("node tag", 0, kMaxTag);
    add_node(t, c, tag, read_xyz(t));
  }
  t.expect("$EndNodes");
}

/// The four node tags of a tetrahedron, which must end its line.
std::array<int, 4> read_tet_nodes(TextCursor& t, const MshContent& c) {
  std::array<int, 4> tet{};
  for (int& node : tet) node = node_row(t, c, t.integer("node tag", 0, kMaxTag));
  if (!t.at_line_end()) t.fail("a tetrahedron (element type 4) has 4 nodes, got more on this line");
  return tet;
}

void read_elements_v2(TextCursor& t, MshContent& c) {
  const std::int64_t n = t.integer("number of elements", 0, kMaxCount);
  t.check_count(n, kMinElementBytes, "element");
  for (std::int64_t i = 0; i < n; ++i) {
    t.integer("element tag", 0, kMaxTag);
    const std::int64_t type = t.integer("element type", 1, kMaxCount);
    const std::int64_t ntags = t.integer("number of tags", 0, 64);
    if (type != kMshTetra) {
      t.rest_of_line();
      continue;
    }
    int physical = 0;
    for (std::int64_t k = 0; k < ntags; ++k) {
      const auto tag = static_cast<int>(t.integer("element tag value", INT32_MIN, INT32_MAX));
      if (k == 0) physical = tag;
    }
    c.tets.push_back(read_tet_nodes(t, c));
    c.region.push_back(physical);
  }
  t.expect("$EndElements");
}

void read_entities_v4(TextCursor& t, MshContent& c) {
  std::array<std::int64_t, 4> counts{};
  for (std::int64_t& n : counts) n = t.integer("number of entities", 0, kMaxCount);
  t.rest_of_line();
  for (int dim = 0; dim < 3; ++dim) {
    t.check_count(counts[dim], 2, "entity");
    for (std::int64_t i = 0; i < counts[dim]; ++i) t.rest_of_line();  // one entity per line
  }
  t.check_count(counts[3], kMinNodeBytes, "volume entity");
  for (std::int64_t i = 0; i < counts[3]; ++i) {
    const std::int64_t tag = t.integer("volume tag", 0, kMaxTag);
    for (int k = 0; k < 6; ++k) t.real("bounding box coordinate");
    const std::int64_t nphys = t.integer("number of physical tags", 0, kMaxCount);
    if (nphys > 0) c.volume_physical[tag] = static_cast<int>(t.integer("physical tag", INT32_MIN, INT32_MAX));
    t.rest_of_line();
  }
  t.expect("$EndEntities");
}

void read_nodes_v4(TextCursor& t, MshContent& c) {
  const std::int64_t blocks = t.integer("number of node blocks", 0, kMaxCount);
  const std::int64_t n = t.integer("number of nodes", 0, kMaxCount);
  t.integer("min node tag", 0, kMaxTag);
  t.integer("max node tag", 0, kMaxTag);
  t.check_count(n, kMinNodeBytes, "node");
  t.check_count(blocks, kMinNodeBytes, "node block");
  c.coords.reserve(3 * static_cast<std::size_t>(n));
  c.node_of.reserve(static_cast<std::size_t>(n));
  std::vector<std::int64_t> tags;
  for (std::int64_t b = 0; b < blocks; ++b) {
    const std::int64_t dim = t.integer("entity dimension", 0, 3);
    t.integer("entity tag", 0, kMaxTag);
    const bool parametric = t.integer("parametric flag", 0, 1) == 1;
    const std::int64_t m = t.integer("number of nodes in block", 0, n - static_cast<std::int64_t>(c.coords.size() / 3));
    tags.resize(static_cast<std::size_t>(m));
    for (std::int64_t& tag : tags) tag = t.integer("node tag", 0, kMaxTag);
    for (const std::int64_t tag : tags) {
      add_node(t, c, tag, read_xyz(t));
      for (std::int64_t k = 0; parametric && k < dim; ++k) t.real("parametric coordinate");
    }
  }
  if (static_cast<std::int64_t>(c.coords.size() / 3) != n)
    t.fail("expected " + std::to_string(n) + " nodes, the blocks hold " + std::to_string(c.coords.size() / 3));
  t.expect("$EndNodes");
}

void read_elements_v4(TextCursor& t, MshContent& c) {
  const std::int64_t blocks = t.integer("number of element blocks", 0, kMaxCount);
  const std::int64_t n = t.integer("number of elements", 0, kMaxCount);
  t.integer("min element tag", 0, kMaxTag);
  t.integer("max element tag", 0, kMaxTag);
  t.check_count(n, 2 * 2, "element");
  t.check_count(blocks, kMinNodeBytes, "element block");
  std::int64_t seen = 0;
  for (std::int64_t b = 0; b < blocks; ++b) {
    t.integer("entity dimension", 0, 3);
    const std::int64_t entity = t.integer("entity tag", 0, kMaxTag);
    const std::int64_t type = t.integer("element type", 1, kMaxCount);
    const std::int64_t m = t.integer("number of elements in block", 0, n - seen);
    seen += m;
    t.rest_of_line();
    const auto physical = c.volume_physical.find(entity);
    const int region = physical == c.volume_physical.end() ? 0 : physical->second;
    for (std::int64_t i = 0; i < m; ++i) {
      if (type != kMshTetra) {
        t.rest_of_line();
        continue;
      }
      t.integer("element tag", 0, kMaxTag);
      c.tets.push_back(read_tet_nodes(t, c));
      c.region.push_back(region);
    }
  }
  if (seen != n) t.fail("expected " + std::to_string(n) + " elements, the blocks hold " + std::to_string(seen));
  t.expect("$EndElements");
}

/// Skips an unknown section up to its $End line.
void skip_section(TextCursor& t, std::string_view name) {
  const std::string end = "$End" + std::string(name.substr(1));
  for (std::string_view token = t.token(); token != end; token = t.token()) {
    if (token.empty()) t.fail("expected '" + end + "', got end of file");
  }
}

void read_section(TextCursor& t, std::string_view name, MshContent& c) {
  const bool v4 = c.major == 4;
  if (name == "$Nodes") {
    if (!c.coords.empty() || !c.node_of.empty()) t.fail("second $Nodes section");
    v4 ? read_nodes_v4(t, c) : read_nodes_v2(t, c);
  } else if (name == "$Elements") {
    v4 ? read_elements_v4(t, c) : read_elements_v2(t, c);
  } else if (name == "$Entities" && v4) {
    read_entities_v4(t, c);
  } else {
    skip_section(t, name);
  }
}

}  // namespace

TetMesh parse_msh(std::string_view bytes, const std::string& file) {
  TextCursor t(bytes, file);
  MshContent c;
  t.expect("$MeshFormat");
  read_format(t, c);
  for (std::string_view name = t.token(); !name.empty(); name = t.token()) {
    if (name.front() != '$') t.fail("expected a section ($Nodes, $Elements, ...), got '" + std::string(name.substr(0, 30)) + "'");
    if (name == "$MeshFormat") t.fail("second $MeshFormat section");
    read_section(t, name, c);
  }
  TetMesh mesh;
  const auto nv = static_cast<Index>(c.coords.size() / 3);
  mesh.V = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(c.coords.data(), nv, 3);
  mesh.T.resize(static_cast<Index>(c.tets.size()), 4);
  for (std::size_t i = 0; i < c.tets.size(); ++i) {
    for (int k = 0; k < 4; ++k) mesh.T(static_cast<Index>(i), k) = c.tets[i][k];
  }
  mesh.region = Eigen::Map<const Eigen::VectorXi>(c.region.data(), static_cast<Index>(c.region.size()));
  return mesh;
}

}  // namespace softinv
