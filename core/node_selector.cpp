#include "core/node_selector.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/errors.hpp"

namespace softinv {

namespace {
double parse_number(const std::string& text, const std::string& context) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) {
    throw InvalidArgument("expected a finite number in '" + context + "', got '" + text + "'");
  }
  return v;
}
}  // namespace

NodeSelector parse_node_selector(const std::string& text) {
  const auto op = text.find_first_of("<>");
  if (text.size() < 3 || op != 1 || (text[0] != 'x' && text[0] != 'y' && text[0] != 'z')) {
    throw InvalidArgument("expected AXIS<VALUE or AXIS>VALUE (AXIS one of x, y, z), got '" + text + "'");
  }
  NodeSelector s;
  s.axis = text[0] - 'x';
  s.below = text[1] == '<';
  s.value = parse_number(text.substr(2), text);
  return s;
}

Vec3 parse_vec3(const std::string& text) {
  std::stringstream ss(text);
  std::string item;
  std::vector<double> v;
  while (std::getline(ss, item, ',')) v.push_back(parse_number(item, text));
  if (v.size() != 3) {
    throw InvalidArgument("expected three comma-separated numbers X,Y,Z, got '" + text + "'");
  }
  return {v[0], v[1], v[2]};
}

std::pair<NodeSelector, Vec3> parse_selected_load(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) {
    throw InvalidArgument("expected AXIS>VALUE:FX,FY,FZ, got '" + text + "'");
  }
  return {parse_node_selector(text.substr(0, colon)), parse_vec3(text.substr(colon + 1))};
}

std::vector<Index> select_nodes(const Eigen::MatrixX3d& V, const NodeSelector& s) {
  std::vector<Index> out;
  for (Index i = 0; i < V.rows(); ++i) {
    const double c = V(i, s.axis);
    if (s.below ? c < s.value : c > s.value) out.push_back(i);
  }
  return out;
}

}  // namespace softinv
