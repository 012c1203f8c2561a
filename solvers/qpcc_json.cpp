/// @file qpcc_json.cpp
#include "solvers/qpcc_json.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

#include "core/errors.hpp"

namespace softinv::qpcc {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "softinv-qpcc-1";

/// Field access that names the field in every error.
class Reader {
 public:
  Reader(const json& j, const std::string& source) : j_(j), source_(source) {}

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw ParseError(source_, 0, "field \"" + field + "\": " + what);
  }
  const json& at(const std::string& field) const {
    if (!j_.contains(field)) fail(field, "missing");
    return j_.at(field);
  }
  double number(const json& v, const std::string& field) const {
    if (!v.is_number()) fail(field, "expected a number, got " + std::string(v.type_name()));
    return v.get<double>();
  }
  std::optional<double> number_or_null(const json& v, const std::string& field) const {
    if (v.is_null()) return std::nullopt;
    return number(v, field);
  }
  Index count(const std::string& field) const {
    const json& v = at(field);
    if (!v.is_number_integer() || v.get<long long>() < 0) fail(field, "expected a non-negative integer");
    return static_cast<Index>(v.get<long long>());
  }
  Eigen::VectorXd vector(const json& v, const std::string& field, Index size) const {
    if (!v.is_array()) fail(field, "expected an array, got " + std::string(v.type_name()));
    if (static_cast<Index>(v.size()) != size) {
      fail(field, "expected " + std::to_string(size) + " numbers, got " + std::to_string(v.size()));
    }
    Eigen::VectorXd out(size);
    for (Index i = 0; i < size; ++i) {
      out[i] = number(v[static_cast<std::size_t>(i)], field + "[" + std::to_string(i) + "]");
    }
    return out;
  }
  Eigen::MatrixXd matrix(const std::string& field, Index size) const {
    const json& v = at(field);
    if (!v.is_array() || static_cast<Index>(v.size()) != size) {
      fail(field, "expected " + std::to_string(size) + " rows (ne + na + 3 nc), got " +
                      (v.is_array() ? std::to_string(v.size()) : std::string(v.type_name())));
    }
    Eigen::MatrixXd out(size, size);
    for (Index r = 0; r < size; ++r) {
      out.row(r) = vector(v[static_cast<std::size_t>(r)], field + "[" + std::to_string(r) + "]", size).transpose();
    }
    return out;
  }

 private:
  const json& j_;
  const std::string& source_;
};

ActuatorLimits read_actuator(const Reader& rd, const json& a, const std::string& name) {
  if (!a.is_object()) rd.fail(name, "expected an object");
  ActuatorLimits l;
  auto get = [&](const char* key) -> std::optional<double> {
    if (!a.contains(key)) return std::nullopt;
    return rd.number_or_null(a.at(key), name + "." + key);
  };
  l.force_min = get("force_min");
  l.force_max = get("force_max");
  l.disp_min = get("disp_min");
  l.disp_max = get("disp_max");
  return l;
}

std::optional<WarmStart> read_warm_start(const Reader& rd, const json& j, const Problem& p) {
  if (!j.contains("warm_start") || j.at("warm_start").is_null()) return std::nullopt;
  const json& w = j.at("warm_start");
  if (!w.is_object() || !w.contains("lambda") || !w.contains("sticking")) {
    rd.fail("warm_start", "expected an object with \"lambda\" and \"sticking\"");
  }
  WarmStart ws;
  ws.lambda = rd.vector(w.at("lambda"), "warm_start.lambda", p.n_variables());
  const json& s = w.at("sticking");
  if (!s.is_array() || static_cast<Index>(s.size()) != p.n_contacts) {
    rd.fail("warm_start.sticking", "expected " + std::to_string(p.n_contacts) + " booleans");
  }
  for (const json& b : s) {
    if (!b.is_boolean()) rd.fail("warm_start.sticking", "expected booleans, got " + std::string(b.type_name()));
    ws.sticking.push_back(b.get<bool>() ? kSticking : kInactive);
  }
  if (w.contains("sliding")) {  // friction only; absent in files without it
    const json& sl = w.at("sliding");
    if (!sl.is_array() || static_cast<Index>(sl.size()) != p.n_contacts) {
      rd.fail("warm_start.sliding", "expected " + std::to_string(p.n_contacts) + " numbers (0, 1 or -1)");
    }
    for (std::size_t i = 0; i < sl.size(); ++i) {
      if (!sl[i].is_number_integer()) {
        rd.fail("warm_start.sliding",
                "expected 0, 1 (forward) or -1 (back), got " + std::string(sl[i].type_name()));
      }
      const int dir = sl[i].get<int>();
      if (dir == 0) continue;
      if (!p.has_sliding() || ws.sticking[i] != kInactive || (dir != 1 && dir != -1)) {
        rd.fail("warm_start.sliding",
                "expected ±1 only with friction and on a contact that is not also sticking");
      }
      ws.sticking[i] = dir > 0 ? kSliding : kSlidingBack;
    }
  }
  return ws;
}

json number_or_null(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json vector_json(const Eigen::VectorXd& v) { return json(std::vector<double>(v.data(), v.data() + v.size())); }

/// The contacts in `mode` as booleans.
json modes_json(const std::vector<std::uint8_t>& modes, std::uint8_t mode) {
  json out = json::array();
  for (auto m : modes) out.push_back(m == mode);
  return out;
}

/// The sliding contacts as 1 (forward, along d), −1 (back) and 0 (not sliding).
json sliding_json(const std::vector<std::uint8_t>& modes) {
  json out = json::array();
  for (auto m : modes) out.push_back(m == kSliding ? 1 : m == kSlidingBack ? -1 : 0);
  return out;
}

bool any_sliding(const std::vector<std::uint8_t>& modes) {
  return std::any_of(modes.begin(), modes.end(),
                     [](std::uint8_t m) { return m == kSliding || m == kSlidingBack; });
}

void write_text(const std::string& path, const json& j) {
  std::ofstream out(path);
  if (!out) throw Error("cannot open \"" + path + "\" for writing");
  out << j.dump(1) << "\n";
  if (!out) throw Error("cannot write \"" + path + "\"");
}

}  // namespace

ProblemFile problem_from_json(const json& j, const std::string& source) {
  Reader rd(j, source);
  if (!j.is_object()) rd.fail("(top level)", "expected an object");
  if (!rd.at("format").is_string() || rd.at("format").get<std::string>() != kFormat) {
    rd.fail("format", std::string("expected \"") + kFormat + "\", got " + rd.at("format").dump());
  }
  ProblemFile file;
  Problem& p = file.problem;
  p.n_effector_rows = rd.count("n_effector_rows");
  p.n_actuators = rd.count("n_actuators");
  p.n_contacts = rd.count("n_contacts");
  p.W = rd.matrix("W", p.size());
  p.delta_free = rd.vector(rd.at("delta_free"), "delta_free", p.size());
  if (j.contains("effector_weights") && !j.at("effector_weights").is_null()) {
    p.effector_weights = rd.vector(j.at("effector_weights"), "effector_weights", p.n_effector_rows);
  }
  const json& acts = rd.at("actuators");
  if (!acts.is_array() || static_cast<Index>(acts.size()) != p.n_actuators) {
    rd.fail("actuators", "expected " + std::to_string(p.n_actuators) + " objects (n_actuators)");
  }
  for (std::size_t a = 0; a < acts.size(); ++a) {
    p.actuators.push_back(read_actuator(rd, acts[a], "actuators[" + std::to_string(a) + "]"));
  }
  p.energy_weight = rd.number(rd.at("energy_weight"), "energy_weight");
  p.scale_energy_weight = false;  // a file stores ε as used
  if (j.contains("contact_energy_weight"))  // absent in files written before the contact-work variant: 0
    p.contact_energy_weight = rd.number(rd.at("contact_energy_weight"), "contact_energy_weight");
  p.min_total_normal_force = rd.number_or_null(rd.at("min_total_normal_force"), "min_total_normal_force");
  if (j.contains("friction_coefficient"))  // absent in files written before the friction variant: none
    p.friction_coefficient = rd.number_or_null(rd.at("friction_coefficient"), "friction_coefficient");
  if (j.contains("friction_sliding")) {
    if (!j.at("friction_sliding").is_boolean()) rd.fail("friction_sliding", "expected a boolean");
    p.friction_sliding = j.at("friction_sliding").get<bool>();
  }
  if (j.contains("friction_slip") && !j.at("friction_slip").is_null())
    p.friction_slip = rd.vector(rd.at("friction_slip"), "friction_slip", 2 * p.n_contacts);
  try {
    validate(p);
  } catch (const InvalidArgument& e) {
    throw ParseError(source, 0, e.what());
  }
  file.warm_start = read_warm_start(rd, j, p);
  return file;
}

ProblemFile read_problem_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ParseError(path, 0, "cannot open the file");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    throw ParseError(path, e.byte, std::string("malformed JSON: ") + e.what());
  }
  return problem_from_json(j, path);
}

json problem_to_json(const Problem& p, const std::optional<WarmStart>& warm_start) {
  json j;
  j["format"] = kFormat;
  j["n_effector_rows"] = p.n_effector_rows;
  j["n_actuators"] = p.n_actuators;
  j["n_contacts"] = p.n_contacts;
  json W = json::array();
  for (Index r = 0; r < p.W.rows(); ++r) W.push_back(vector_json(p.W.row(r).transpose()));
  j["W"] = W;
  j["delta_free"] = vector_json(p.delta_free);
  j["effector_weights"] = p.effector_weights.size() ? vector_json(p.effector_weights)
                                                    : vector_json(Eigen::VectorXd::Ones(p.n_effector_rows));
  json acts = json::array();
  for (Index a = 0; a < p.n_actuators; ++a) {
    const ActuatorLimits l = p.actuators.empty() ? ActuatorLimits{} : p.actuators[static_cast<std::size_t>(a)];
    acts.push_back({{"force_min", number_or_null(l.force_min)}, {"force_max", number_or_null(l.force_max)},
                    {"disp_min", number_or_null(l.disp_min)}, {"disp_max", number_or_null(l.disp_max)}});
  }
  j["actuators"] = acts;
  j["energy_weight"] = effective_energy_weight(p);  // ε as used: replaying the file solves the same QPCC
  j["contact_energy_weight"] = effective_contact_energy_weight(p);
  j["min_total_normal_force"] = number_or_null(p.min_total_normal_force);
  j["friction_coefficient"] = number_or_null(p.friction_coefficient);
  if (p.has_friction()) j["friction_sliding"] = p.friction_sliding;
  if (p.friction_slip.size()) j["friction_slip"] = vector_json(p.friction_slip);
  if (warm_start) {
    j["warm_start"] = {{"lambda", vector_json(warm_start->lambda)},
                       {"sticking", modes_json(warm_start->sticking, kSticking)}};
    if (any_sliding(warm_start->sticking)) j["warm_start"]["sliding"] = sliding_json(warm_start->sticking);
  }
  return j;
}

void write_problem_file(const std::string& path, const Problem& p, const std::optional<WarmStart>& warm_start) {
  write_text(path, problem_to_json(p, warm_start));
}

json result_to_json(const Result& r) {
  json releases = json::array();
  for (const ReleaseEvent& e : r.releases) {
    releases.push_back({{"actuator", e.actuator}, {"held_force", e.held_force}, {"reason", e.reason}});
  }
  return {{"format", kFormat},
          {"status", to_string(r.status)},
          {"lambda", vector_json(r.lambda)},
          {"sticking", modes_json(r.sticking, kSticking)},
          {"sliding", sliding_json(r.sticking)},
          {"objective", r.objective},
          {"pivots", r.pivots},
          {"qp_iterations", r.qp_iterations},
          {"qp_solves", r.qp_solves},
          {"nodes", r.nodes},
          {"cold_restarts", r.cold_restarts},
          {"time_limit_reached", r.time_limit_reached},
          {"relaxation_infeasible", r.relaxation_infeasible},
          {"time_ms", r.time_ms},
          {"primal_residual", r.primal_residual},
          {"dual_residual", r.dual_residual},
          {"complementarity", r.complementarity},
          {"effective_energy_weight", r.effective_energy_weight},
          {"releases", releases}};
}

void write_result_file(const std::string& path, const Result& result) { write_text(path, result_to_json(result)); }

void apply_warm_start(const Problem& p, const WarmStart& w, Workspace& ws) {
  if (w.lambda.size() != p.n_variables() || static_cast<Index>(w.sticking.size()) != p.n_contacts) {
    throw InvalidArgument("qpcc warm start: expected " + std::to_string(p.n_variables()) + " forces and " +
                          std::to_string(p.n_contacts) + " modes, got " + std::to_string(w.lambda.size()) +
                          " and " + std::to_string(w.sticking.size()));
  }
  ws.has_previous = true;
  ws.previous_actuators = p.n_actuators;
  ws.previous_contacts = p.n_contacts;
  ws.previous_lambda = w.lambda;
  ws.previous_sticking = w.sticking;
  ws.previous_row_state.clear();
  ws.previous_bound_state.clear();
}

}  // namespace softinv::qpcc
