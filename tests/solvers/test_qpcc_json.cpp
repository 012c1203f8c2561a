/// @file test_qpcc_json.cpp
/// The softinv-qpcc-1 format: a problem round-trips exactly, a result has its fields, malformed files
/// give a ParseError naming the field.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/errors.hpp"
#include "solvers/pivoting.hpp"
#include "solvers/qpcc_json.hpp"
#include "solvers/random_qpcc.hpp"

namespace qpcc_json_test {
namespace {

using softinv::qpcc::Problem;

Problem sample() {
  softinv::qpcc::RandomProblemShape s;
  s.n_effector_rows = 3;
  s.n_actuators = 2;
  s.n_contacts = 2;
  s.scale_energy_weight = false;  // a file stores ε as used
  Problem p = softinv::qpcc::random_problem(s, 12);
  p.actuators[1].disp_max.reset();  // a null bound
  p.min_total_normal_force = 0.01;
  p.effector_weights = Eigen::Vector3d(1.0, 2.0, 0.5);
  p.contact_energy_weight = 0.03;
  return p;
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("softinv_test_" + name)).string();
}

TEST(QpccJson, ProblemRoundTripsExactly) {
  const Problem p = sample();
  softinv::qpcc::WarmStart w{Eigen::VectorXd::LinSpaced(8, 0.0, 0.7), {1, 0}};
  const std::string path = temp_path("roundtrip.json");
  softinv::qpcc::write_problem_file(path, p, w);
  const auto file = softinv::qpcc::read_problem_file(path);
  std::remove(path.c_str());
  const Problem& q = file.problem;
  EXPECT_EQ(q.W, p.W);  // doubles are printed with round-trip precision
  EXPECT_EQ(q.delta_free, p.delta_free);
  EXPECT_EQ(q.effector_weights, p.effector_weights);
  EXPECT_EQ(q.n_effector_rows, 3);
  EXPECT_EQ(q.n_actuators, 2);
  EXPECT_EQ(q.n_contacts, 2);
  ASSERT_EQ(q.actuators.size(), 2U);
  for (std::size_t a = 0; a < 2; ++a) {
    EXPECT_EQ(q.actuators[a].force_min, p.actuators[a].force_min);
    EXPECT_EQ(q.actuators[a].force_max, p.actuators[a].force_max);
    EXPECT_EQ(q.actuators[a].disp_min, p.actuators[a].disp_min);
    EXPECT_EQ(q.actuators[a].disp_max, p.actuators[a].disp_max);
  }
  EXPECT_FALSE(q.actuators[1].disp_max.has_value());
  EXPECT_EQ(q.energy_weight, p.energy_weight);
  EXPECT_EQ(q.contact_energy_weight, p.contact_energy_weight);
  EXPECT_FALSE(q.scale_energy_weight);
  EXPECT_EQ(q.min_total_normal_force, p.min_total_normal_force);
  ASSERT_TRUE(file.warm_start.has_value());
  EXPECT_EQ(file.warm_start->lambda, w.lambda);
  EXPECT_EQ(file.warm_start->sticking, w.sticking);
  EXPECT_EQ(softinv::qpcc::problem_to_json(q, file.warm_start), softinv::qpcc::problem_to_json(p, w));
}

TEST(QpccJson, FrictionRoundTrips) {
  // μ, the reference slips and a warm start with a contact sliding back: written and read back the same.
  Problem p = sample();
  p.friction_coefficient = 0.6;
  p.friction_slip = Eigen::Vector4d(0.5, -0.25, 0.0, 1.0);
  softinv::qpcc::WarmStart w{Eigen::VectorXd::LinSpaced(8, 0.0, 0.7),
                             {softinv::qpcc::kSlidingBack, softinv::qpcc::kSticking}};
  const std::string path = temp_path("friction.json");
  softinv::qpcc::write_problem_file(path, p, w);
  const auto file = softinv::qpcc::read_problem_file(path);
  std::remove(path.c_str());
  EXPECT_EQ(file.problem.friction_coefficient, p.friction_coefficient);
  EXPECT_EQ(file.problem.friction_slip, p.friction_slip);
  ASSERT_TRUE(file.warm_start.has_value());
  EXPECT_EQ(file.warm_start->sticking, w.sticking);
  // Without μ a sliding warm start is refused, naming the field.
  nlohmann::json j = softinv::qpcc::problem_to_json(p, w);
  j["friction_coefficient"] = nullptr;
  j.erase("friction_slip");
  try {
    (void)softinv::qpcc::problem_from_json(j, "friction.json");
    ADD_FAILURE() << "a sliding warm start without friction was accepted";
  } catch (const softinv::ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("warm_start.sliding"), std::string::npos) << e.what();
  }
}

TEST(QpccJson, ResultHasTheDocumentedFields) {
  const Problem p = sample();
  softinv::qpcc::Workspace ws;
  softinv::qpcc::Result r;
  softinv::qpcc::PivotingSolver().solve(p, {}, ws, r);
  const nlohmann::json j = softinv::qpcc::result_to_json(r);
  for (const char* key : {"status", "lambda", "sticking", "objective", "pivots", "qp_iterations", "time_ms"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["lambda"].size(), 8U);
  EXPECT_EQ(j["sticking"].size(), 2U);
  EXPECT_EQ(j["status"], "solved");
  EXPECT_EQ(j["objective"].get<double>(), r.objective);
}

/// Parses `text` with one field replaced and returns the ParseError message ("" if none).
std::string error_with(const std::string& field, const nlohmann::json& value) {
  nlohmann::json j = softinv::qpcc::problem_to_json(sample());
  if (value.is_discarded()) j.erase(field);
  else j[field] = value;
  try {
    softinv::qpcc::problem_from_json(j, "test.json");
  } catch (const softinv::ParseError& e) {
    return e.what();
  }
  return "";
}

TEST(QpccJson, MalformedFieldsAreNamed) {
  EXPECT_NE(error_with("format", "softinv-qpcc-0").find("format"), std::string::npos);
  EXPECT_NE(error_with("W", nlohmann::json::array()).find("\"W\""), std::string::npos);
  EXPECT_NE(error_with("delta_free", nlohmann::json::array({1.0})).find("delta_free"), std::string::npos);
  EXPECT_NE(error_with("n_contacts", 3).find('W'), std::string::npos);  // inconsistent sizes
  EXPECT_NE(error_with("n_actuators", -1).find("n_actuators"), std::string::npos);
  EXPECT_NE(error_with("energy_weight", "small").find("energy_weight"), std::string::npos);
  EXPECT_NE(error_with("actuators", nlohmann::json::array()).find("actuators"), std::string::npos);
  EXPECT_NE(error_with("min_total_normal_force", nlohmann::json::value_t::discarded).find("min_total_normal_force"),
            std::string::npos);
  EXPECT_NE(error_with("effector_weights", nlohmann::json::array({1, 2})).find("effector_weights"),
            std::string::npos);
}

TEST(QpccJson, MalformedJsonIsAParseError) {
  const std::string path = temp_path("broken.json");
  std::ofstream(path) << "{\"format\": \"softinv-qpcc-1\", ";
  EXPECT_THROW(softinv::qpcc::read_problem_file(path), softinv::ParseError);
  std::remove(path.c_str());
  EXPECT_THROW(softinv::qpcc::read_problem_file(temp_path("does_not_exist.json")), softinv::ParseError);
}

}  // namespace
}  // namespace qpcc_json_test
