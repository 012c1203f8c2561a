/// @file test_mesh_vtu.cpp
/// VTU and PVD writers: write, then parse the XML back with a minimal reader.

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "core/parse_cursor.hpp"
#include "core/vtu_writer.hpp"

namespace softinv {
namespace mesh_vtu_test {
namespace {

/// The values of each named DataArray of an ASCII .vtu file, in file order.
std::map<std::string, std::vector<double>> data_arrays(const std::string& xml) {
  std::map<std::string, std::vector<double>> arrays;
  const std::regex array(R"re(<DataArray type="(\w+)" Name="([^"]+)"[^>]*>([^<]*)</DataArray>)re");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), array); it != std::sregex_iterator(); ++it) {
    std::istringstream values((*it)[3].str());
    std::vector<double>& out = arrays[(*it)[2].str()];
    for (double v = 0; values >> v;) out.push_back(v);
  }
  return arrays;
}

class VtuWriter : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("softinv_test_vtu_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::create_directories(dir_);
    X_.resize(5, 3);
    X_ << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1.0 / 3.0, 1e-300, -2.5e7;
    T_.resize(2, 4);
    T_ << 0, 1, 2, 3, 1, 2, 3, 4;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path dir_;
  Eigen::MatrixX3d X_;
  Eigen::MatrixX4i T_;
};

TEST_F(VtuWriter, WritesPositionsCellsAndNamedArraysThatReadBackExactly) {
  VtuFields fields;
  const Eigen::MatrixXd u = Eigen::MatrixXd::Random(5, 3);  // Eigen's fixed default seed
  fields.point_data.push_back({"displacement", u});
  fields.cell_data.push_back({"region", Eigen::Vector2d(3, 7), VtuArray::Type::int32});
  fields.cell_data.push_back({"von_mises", Eigen::Vector2d(0.125, 1e-9)});
  const std::filesystem::path path = dir_ / "mesh.vtu";
  write_vtu(path, X_, T_, fields);
  const std::string xml = read_file_bytes(path);
  EXPECT_NE(xml.find("NumberOfPoints=\"5\" NumberOfCells=\"2\""), std::string::npos);
  const auto arrays = data_arrays(xml);
  ASSERT_EQ(arrays.at("positions").size(), 15u);
  for (Index i = 0; i < 5; ++i)
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(arrays.at("positions")[3 * i + k], X_(i, k));  // shortest round-trip text: exact
      EXPECT_EQ(arrays.at("displacement")[3 * i + k], u(i, k));
    }
  EXPECT_EQ(arrays.at("connectivity"), (std::vector<double>{0, 1, 2, 3, 1, 2, 3, 4}));
  EXPECT_EQ(arrays.at("offsets"), (std::vector<double>{4, 8}));
  EXPECT_EQ(arrays.at("types"), (std::vector<double>{10, 10}));
  EXPECT_EQ(arrays.at("region"), (std::vector<double>{3, 7}));
  EXPECT_EQ(arrays.at("von_mises"), (std::vector<double>{0.125, 1e-9}));
  EXPECT_NE(xml.find("type=\"Int32\" Name=\"region\""), std::string::npos);
}

TEST_F(VtuWriter, RejectsMismatchedArraysBadIndicesAndNames) {
  VtuFields wrong_rows;
  wrong_rows.point_data.push_back({"velocity", Eigen::MatrixXd::Zero(4, 3)});
  EXPECT_THROW(write_vtu(dir_ / "a.vtu", X_, T_, wrong_rows), InvalidArgument);
  VtuFields bad_name;
  bad_name.cell_data.push_back({"a\"b", Eigen::MatrixXd::Zero(2, 1)});
  EXPECT_THROW(write_vtu(dir_ / "b.vtu", X_, T_, bad_name), InvalidArgument);
  Eigen::MatrixX4i bad_T = T_;
  bad_T(1, 3) = 5;
  EXPECT_THROW(write_vtu(dir_ / "c.vtu", X_, bad_T), InvalidArgument);
  EXPECT_THROW(write_vtu(dir_ / "no_such_dir" / "d.vtu", X_, T_), Error);
}

TEST_F(VtuWriter, PvdListsEveryStepInOrder) {
  PvdWriter pvd(dir_ / "run.pvd");
  for (int step = 0; step < 3; ++step) {
    VtuFields fields;
    fields.point_data.push_back({"displacement", Eigen::MatrixXd::Constant(5, 3, step)});
    const std::filesystem::path vtu = pvd.write_step(0.01 * step, X_, T_, fields);
    EXPECT_TRUE(std::filesystem::exists(vtu));
  }
  EXPECT_EQ(pvd.num_steps(), 3u);
  const std::string xml = read_file_bytes(dir_ / "run.pvd");
  const std::regex dataset(R"re(<DataSet timestep="([^"]+)"[^>]* file="([^"]+)"/>)re");
  std::vector<std::pair<double, std::string>> steps;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), dataset); it != std::sregex_iterator(); ++it)
    steps.emplace_back(std::stod((*it)[1].str()), (*it)[2].str());
  ASSERT_EQ(steps.size(), 3u);
  for (int step = 0; step < 3; ++step) {
    EXPECT_EQ(steps[step].first, 0.01 * step);  // written with 17 digits: exact
    const auto arrays = data_arrays(read_file_bytes(dir_ / steps[step].second));
    EXPECT_EQ(arrays.at("displacement").front(), step);
  }
  EXPECT_THROW(pvd.write_step(0.0, X_, T_), InvalidArgument);  // time going back
  EXPECT_THROW(pvd.write_step(std::nan(""), X_, T_), InvalidArgument);
}

}  // namespace
}  // namespace mesh_vtu_test
}  // namespace softinv
