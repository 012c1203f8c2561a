/// @file vtk_reader.cpp
#include "core/vtk_reader.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "core/parse_cursor.hpp"
#include "core/vtk_cell_type.hpp"

namespace softinv {

namespace {

constexpr std::int64_t kMaxIndex = std::numeric_limits<int>::max();

/// A legacy VTK data type: its size in binary files and whether it holds integers.
struct VtkType {
  std::size_t bytes;
  bool integer;
  bool is_signed;
};

std::optional<VtkType> vtk_type(std::string_view name) {
  struct Entry {
    std::string_view name;
    VtkType type;
  };
  static constexpr std::array<Entry, 14> kTypes{{{"unsigned_char", {1, true, false}},
                                                 {"char", {1, true, true}},
                                                 {"unsigned_short", {2, true, false}},
                                                 {"short", {2, true, true}},
                                                 {"unsigned_int", {4, true, false}},
                                                 {"int", {4, true, true}},
                                                 {"unsigned_long", {8, true, false}},
                                                 {"long", {8, true, true}},
                                                 {"vtktypeuint64", {8, true, false}},
                                                 {"vtktypeint64", {8, true, true}},
                                                 {"vtkIdType", {4, true, true}},
                                                 {"float", {4, false, true}},
                                                 {"double", {8, false, true}},
                                                 {"bit", {0, true, false}}}};
  for (const Entry& e : kTypes) {
    if (e.name == name) return e.type;
  }
  return std::nullopt;
}

/// Reads the values of a VTK section, as text tokens or as big-endian binary data.
class VtkStream {
 public:
  VtkStream(std::string_view bytes, const std::string& file) : text_(bytes, file) {}

  TextCursor& text() { return text_; }
  void set_binary(bool binary) { binary_ = binary; }

  VtkType type(std::string_view name) {
    const std::optional<VtkType> t = vtk_type(name);
    if (!t) text_.fail("unknown VTK data type '" + std::string(name) + "'");
    if (t->bytes == 0 && binary_) text_.fail("binary 'bit' arrays are not supported");
    return *t;
  }

  /// Starts `count` values of `type` (ends the header line in binary mode); guards the count.
  void begin(std::uint64_t count, VtkType type, std::string_view what) {
    if (!binary_) {
      constexpr std::size_t kMinTokenBytes = 2;  // one digit and one separator
      text_.check_count(static_cast<std::int64_t>(std::min<std::uint64_t>(count, INT64_MAX)), kMinTokenBytes, what);
      return;
    }
    const std::string_view rest = text_.rest_of_line();
    if (rest.find_first_not_of(" \t") != std::string_view::npos)
      text_.fail("unexpected text after the " + std::string(what) + " header");
    bytes_.emplace(text_.data(), text_.file(), text_.position(), ByteCursor::Endian::big);
    bytes_->check_count(count, std::max<std::size_t>(type.bytes, 1), what);
  }

  /// Resumes text parsing after binary values.
  void end() {
    if (!binary_) return;
    const std::size_t from = text_.position(), to = bytes_->position();
    const auto lines = static_cast<std::size_t>(std::count(text_.data().begin() + static_cast<std::ptrdiff_t>(from),
                                                           text_.data().begin() + static_cast<std::ptrdiff_t>(to), '\n'));
    text_.seek(to, lines);
    bytes_.reset();
  }

  double real(VtkType type, std::string_view what) {
    if (!binary_) return text_.real(what);
    double v = 0.0;
    if (type.integer) {
      v = static_cast<double>(integer(type, what, INT64_MIN, INT64_MAX));
    } else {
      v = type.bytes == 4 ? static_cast<double>(bytes_->float32(what)) : bytes_->float64(what);
    }
    if (!std::isfinite(v)) bytes_->fail("expected a finite " + std::string(what) + ", got " + std::to_string(v));
    return v;
  }

  std::int64_t integer(VtkType type, std::string_view what, std::int64_t lo, std::int64_t hi) {
    if (!binary_) return text_.integer(what, lo, hi);
    if (!type.integer) bytes_->fail("expected an integer type for " + std::string(what));
    const std::uint64_t raw = bytes_->raw(type.bytes, what);
    std::int64_t v = 0;
    if (type.is_signed) {
      const unsigned shift = 64 - 8 * static_cast<unsigned>(type.bytes);  // sign-extend
      v = static_cast<std::int64_t>(raw << shift) >> shift;
    } else if (raw > static_cast<std::uint64_t>(INT64_MAX)) {
      bytes_->fail(std::string(what) + " out of range");
    } else {
      v = static_cast<std::int64_t>(raw);
    }
    if (v < lo || v > hi)
      bytes_->fail("expected " + std::string(what) + " in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                   "], got " + std::to_string(v));
    return v;
  }

  /// Reads and discards `count` values.
  void skip(std::uint64_t count, VtkType type, std::string_view what) {
    begin(count, type, what);
    if (binary_) {
      bytes_->skip(count * type.bytes, what);
    } else {
      for (std::uint64_t i = 0; i < count; ++i) text_.require_token(what);
    }
    end();
  }

 private:
  TextCursor text_;
  std::optional<ByteCursor> bytes_;
  bool binary_ = false;
};

/// What the sections of the file hold, before assembling the mesh.
struct VtkContent {
  std::optional<Eigen::MatrixX3d> points;
  std::vector<int> cell_offsets;  // #cells + 1 offsets into cell_nodes
  std::vector<int> cell_nodes;
  std::optional<std::vector<int>> cell_types;
  std::optional<std::vector<int>> cell_region;
  bool cells_seen = false;
};

void read_header(VtkStream& in) {
  TextCursor& t = in.text();
  const std::string_view magic = t.rest_of_line();
  if (magic.substr(0, 22) != "# vtk DataFile Version")
    t.fail("expected '# vtk DataFile Version x.x' (legacy VTK), got another first line");
  t.rest_of_line();  // title
  const std::string_view mode = t.require_token("ASCII or BINARY");
  if (mode == "BINARY") {
    in.set_binary(true);
  } else if (mode != "ASCII") {
    t.fail("expected ASCII or BINARY, got '" + std::string(mode.substr(0, 20)) + "'");
  }
  t.expect("DATASET");
  const std::string_view kind = t.require_token("a dataset type");
  if (kind != "UNSTRUCTURED_GRID")
    t.fail("expected DATASET UNSTRUCTURED_GRID, got '" + std::string(kind.substr(0, 30)) + "'");
}

void read_points(VtkStream& in, VtkContent& c) {
  TextCursor& t = in.text();
  if (c.points) t.fail("second POINTS section");
  const std::int64_t n = t.integer("number of points", 0, kMaxIndex);
  const VtkType type = in.type(t.require_token("point data type"));
  in.begin(3 * static_cast<std::uint64_t>(n), type, "POINTS");
  Eigen::MatrixX3d V(n, 3);
  for (std::int64_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) V(i, k) = in.real(type, "point coordinate");
  }
  in.end();
  c.points = std::move(V);
}

/// Reads `count` cell offsets or node indices of a VTK 5 cell list ("OFFSETS type" / "CONNECTIVITY type").
std::vector<int> read_index_array(VtkStream& in, std::string_view keyword, std::int64_t count, std::int64_t max) {
  TextCursor& t = in.text();
  t.expect(keyword);
  const VtkType type = in.type(t.require_token("index type"));
  if (!type.integer) t.fail("expected an integer type for " + std::string(keyword));
  in.begin(static_cast<std::uint64_t>(count), type, keyword);
  std::vector<int> values(static_cast<std::size_t>(count));
  for (int& v : values) v = static_cast<int>(in.integer(type, keyword, 0, max));
  in.end();
  return values;
}

/// VTK 5 layout: "CELLS #offsets #connectivity", then OFFSETS (#cells + 1, non-decreasing from 0 to
/// #connectivity) and CONNECTIVITY.
void read_cells_v5(VtkStream& in, VtkContent& c, std::int64_t num_offsets, std::int64_t num_nodes) {
  TextCursor& t = in.text();
  if (num_offsets < 1) t.fail("CELLS: expected at least 1 offset, got " + std::to_string(num_offsets));
  c.cell_offsets = read_index_array(in, "OFFSETS", num_offsets, num_nodes);
  if (c.cell_offsets.front() != 0 || c.cell_offsets.back() != num_nodes)
    t.fail("OFFSETS: expected offsets from 0 to " + std::to_string(num_nodes));
  for (std::size_t i = 1; i < c.cell_offsets.size(); ++i) {
    if (c.cell_offsets[i] < c.cell_offsets[i - 1]) t.fail("OFFSETS: expected non-decreasing offsets at " + std::to_string(i));
  }
  c.cell_nodes = read_index_array(in, "CONNECTIVITY", num_nodes, c.points ? c.points->rows() - 1 : kMaxIndex);
  c.cells_seen = true;
}

void read_cells(VtkStream& in, VtkContent& c) {
  TextCursor& t = in.text();
  if (c.cells_seen) t.fail("second CELLS section");
  const std::int64_t n = t.integer("number of cells", 0, kMaxIndex);
  const std::int64_t size = t.integer("cell list size", 0, kMaxIndex);
  if (t.peek() == "OFFSETS") {
    read_cells_v5(in, c, n, size);
    return;
  }
  const VtkType int32{4, true, true};
  in.begin(static_cast<std::uint64_t>(size), int32, "CELLS");
  if (n > size) t.fail("CELLS: " + std::to_string(n) + " cells cannot fit in a list of " + std::to_string(size));
  const std::int64_t max_node = c.points ? c.points->rows() - 1 : kMaxIndex;
  c.cell_offsets.assign(1, 0);
  c.cell_offsets.reserve(static_cast<std::size_t>(n) + 1);
  c.cell_nodes.reserve(static_cast<std::size_t>(size - n));
  std::int64_t used = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int64_t k = in.integer(int32, "number of cell nodes", 0, size - used - 1);
    used += k + 1;
    for (std::int64_t j = 0; j < k; ++j)
      c.cell_nodes.push_back(static_cast<int>(in.integer(int32, "cell node index", 0, max_node)));
    c.cell_offsets.push_back(static_cast<int>(c.cell_nodes.size()));
  }
  if (used != size)
    t.fail("CELLS: expected a list of " + std::to_string(size) + " integers, the cells hold " + std::to_string(used));
  in.end();
  c.cells_seen = true;
}

void read_cell_types(VtkStream& in, VtkContent& c) {
  TextCursor& t = in.text();
  if (c.cell_types) t.fail("second CELL_TYPES section");
  const std::int64_t n = t.integer("number of cell types", 0, kMaxIndex);
  if (!c.cells_seen || n != static_cast<std::int64_t>(c.cell_offsets.size()) - 1)
    t.fail("CELL_TYPES: expected as many types as CELLS has cells (" +
           std::to_string(c.cells_seen ? c.cell_offsets.size() - 1 : 0) + "), got " + std::to_string(n));
  const VtkType int32{4, true, true};
  in.begin(static_cast<std::uint64_t>(n), int32, "CELL_TYPES");
  std::vector<int> types(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < types.size(); ++i) {
    types[i] = static_cast<int>(in.integer(int32, "cell type", 0, kMaxIndex));
    const int nodes = c.cell_offsets[i + 1] - c.cell_offsets[i];
    if (types[i] == kVtkTetraCellType && nodes != 4)
      t.fail("cell " + std::to_string(i) + ": a tetrahedron (type 10) needs 4 nodes, got " + std::to_string(nodes));
  }
  in.end();
  c.cell_types = std::move(types);
}

/// One attribute of a POINT_DATA or CELL_DATA section (n tuples); integer cell scalars may become regions.
void read_attribute(VtkStream& in, std::string_view keyword, std::int64_t n, bool cells, VtkContent& c) {
  TextCursor& t = in.text();
  const auto un = static_cast<std::uint64_t>(n);
  const VtkType uchar{1, true, false};
  if (keyword == "SCALARS") {
    t.require_token("array name");
    const VtkType type = in.type(t.require_token("data type"));
    std::int64_t comps = 1;
    if (!t.at_line_end()) comps = t.integer("number of components", 1, 4);
    if (t.peek() == "LOOKUP_TABLE") {
      t.token();
      t.require_token("lookup table name");
    }
    if (cells && type.integer && comps == 1 && !c.cell_region) {
      in.begin(un, type, "SCALARS");
      std::vector<int> region(static_cast<std::size_t>(n));
      for (int& r : region) r = static_cast<int>(in.integer(type, "region id", INT32_MIN, INT32_MAX));
      in.end();
      c.cell_region = std::move(region);
      return;
    }
    in.skip(un * static_cast<std::uint64_t>(comps), type, "SCALARS");
  } else if (keyword == "COLOR_SCALARS") {
    t.require_token("array name");
    const std::int64_t comps = t.integer("number of color components", 1, 4);
    in.skip(un * static_cast<std::uint64_t>(comps), uchar, "COLOR_SCALARS");
  } else if (keyword == "LOOKUP_TABLE") {
    t.require_token("table name");
    const std::int64_t size = t.integer("table size", 0, kMaxIndex);
    in.skip(4 * static_cast<std::uint64_t>(size), uchar, "LOOKUP_TABLE");
  } else if (keyword == "VECTORS" || keyword == "NORMALS" || keyword == "TENSORS" || keyword == "TENSORS6") {
    t.require_token("array name");
    const VtkType type = in.type(t.require_token("data type"));
    const std::uint64_t comps = keyword == "TENSORS" ? 9 : keyword == "TENSORS6" ? 6 : 3;
    in.skip(un * comps, type, keyword);
  } else if (keyword == "TEXTURE_COORDINATES") {
    t.require_token("array name");
    const std::int64_t dim = t.integer("texture dimension", 1, 3);
    const VtkType type = in.type(t.require_token("data type"));
    in.skip(un * static_cast<std::uint64_t>(dim), type, keyword);
  } else if (keyword == "GLOBAL_IDS" || keyword == "PEDIGREE_IDS") {
    t.require_token("array name");
    in.skip(un, in.type(t.require_token("data type")), keyword);
  } else {
    t.fail("unknown VTK attribute '" + std::string(keyword.substr(0, 30)) + "'");
  }
}

void read_field(VtkStream& in) {
  TextCursor& t = in.text();
  t.require_token("field name");
  const std::int64_t arrays = t.integer("number of field arrays", 0, kMaxIndex);
  for (std::int64_t a = 0; a < arrays; ++a) {
    t.require_token("field array name");
    const std::int64_t comps = t.integer("number of components", 0, kMaxIndex);
    const std::int64_t tuples = t.integer("number of tuples", 0, kMaxIndex);
    in.skip(static_cast<std::uint64_t>(comps) * static_cast<std::uint64_t>(tuples),
            in.type(t.require_token("data type")), "FIELD array");
  }
}

bool is_section(std::string_view keyword) {
  return keyword.empty() || keyword == "POINTS" || keyword == "CELLS" || keyword == "CELL_TYPES" ||
         keyword == "CELL_DATA" || keyword == "POINT_DATA" || keyword == "FIELD";
}

void read_data_section(VtkStream& in, bool cells, VtkContent& c) {
  TextCursor& t = in.text();
  const std::int64_t n = t.integer(cells ? "number of cell data tuples" : "number of point data tuples", 0, kMaxIndex);
  const std::int64_t expected =
      cells ? static_cast<std::int64_t>(c.cells_seen ? c.cell_offsets.size() - 1 : 0) : (c.points ? c.points->rows() : 0);
  if (n != expected)
    t.fail(std::string(cells ? "CELL_DATA" : "POINT_DATA") + ": expected " + std::to_string(expected) +
           " tuples, got " + std::to_string(n));
  while (!is_section(t.peek())) {
    const std::string_view keyword = t.token();
    read_attribute(in, keyword, n, cells, c);
  }
}

TetMesh assemble(VtkContent& c, TextCursor& t) {
  if (!c.points) t.fail("no POINTS section");
  if (c.cells_seen && !c.cell_types) t.fail("CELLS without CELL_TYPES");
  const Index num_points = c.points->rows();
  std::vector<int> tets;
  const std::size_t num_cells = c.cells_seen ? c.cell_offsets.size() - 1 : 0;
  for (std::size_t i = 0; i < num_cells; ++i) {
    if ((*c.cell_types)[i] != kVtkTetraCellType) continue;
    for (int j = c.cell_offsets[i]; j < c.cell_offsets[i + 1]; ++j) {  // 4 nodes, checked with the types
      if (c.cell_nodes[j] >= num_points)
        t.fail("cell " + std::to_string(i) + ": node index " + std::to_string(c.cell_nodes[j]) +
               " out of range, expected < " + std::to_string(num_points));
    }
    tets.push_back(static_cast<int>(i));
  }
  TetMesh mesh;
  mesh.V = std::move(*c.points);
  mesh.T.resize(static_cast<Index>(tets.size()), 4);
  mesh.region = Eigen::VectorXi::Zero(static_cast<Index>(tets.size()));
  for (std::size_t k = 0; k < tets.size(); ++k) {
    const auto row = static_cast<Index>(k);
    for (int j = 0; j < 4; ++j) mesh.T(row, j) = c.cell_nodes[c.cell_offsets[tets[k]] + j];
    if (c.cell_region) mesh.region(row) = (*c.cell_region)[tets[k]];
  }
  return mesh;
}

}  // namespace

TetMesh parse_vtk(std::string_view bytes, const std::string& file) {
  VtkStream in(bytes, file);
  read_header(in);
  VtkContent content;
  TextCursor& t = in.text();
  for (std::string_view keyword = t.token(); !keyword.empty(); keyword = t.token()) {
    if (keyword == "POINTS") {
      read_points(in, content);
    } else if (keyword == "CELLS") {
      read_cells(in, content);
    } else if (keyword == "CELL_TYPES") {
      read_cell_types(in, content);
    } else if (keyword == "CELL_DATA" || keyword == "POINT_DATA") {
      read_data_section(in, keyword == "CELL_DATA", content);
    } else if (keyword == "FIELD") {
      read_field(in);
    } else {
      t.fail("unknown VTK section '" + std::string(keyword.substr(0, 30)) + "'");
    }
  }
  return assemble(content, t);
}

}  // namespace softinv
