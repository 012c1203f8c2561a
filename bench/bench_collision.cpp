/// @file bench_collision.cpp
/// Collision detection per simulation step on the paper's scenes:
/// - TrunkCup: the trunk's surface nodes against the cup's surface triangles (the trunk's tip inside the
///   cup, touching its wall): refit of the cup's AABB tree + detection, with the brute force over all
///   triangles as the reference; `scale` multiplies both meshes' node counts (1 = the paper's sizes).
/// - Plane: the circular robot's surface nodes against the 10° slope.
/// - Sphere: two fingertip spheres against the cup's surface (refit + detection).
/// Counters: contacts, nodes (tested nodes of A), triangles (of B). Each step perturbs B's positions
/// slightly (seeded), so the refit works on changing data.
/// Run: bench_collision --benchmark_format=json [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <map>
#include <numbers>
#include <random>

#include "core/collision_mesh.hpp"
#include "core/collision_plane.hpp"
#include "core/collision_sphere.hpp"
#include "core/contact_frame.hpp"
#include "core/mesh_generation.hpp"

namespace softinv {
namespace {

Eigen::VectorXd flatten(const Eigen::MatrixX3d& V, const Mat3& R, const Vec3& t) {
  Eigen::VectorXd x(3 * V.rows());
  for (Index i = 0; i < V.rows(); ++i) x.segment<3>(3 * i) = R * V.row(i).transpose() + t;
  return x;
}

struct TrunkCupScene {
  TetMesh trunk;
  TetMesh cup;
  Eigen::VectorXd x_trunk;
  Eigen::VectorXd x_cup;
  std::vector<Index> trunk_nodes;
};

/// The trunk bent over (tip down) into the cup, its tip 1 mm from the cup's inner wall. Built once per
/// scale (serial: gmsh).
const TrunkCupScene& trunk_cup(int scale) {
  static std::map<int, TrunkCupScene> scenes;
  auto it = scenes.find(scale);
  if (it != scenes.end()) return it->second;
  TrunkCupScene s;
  s.trunk = generate_mesh_scaled(TrunkParams{}, scale).mesh;
  s.cup = generate_mesh_scaled(CupParams{}, scale).mesh;
  // Trunk tip (z = 195, radius 7) down into the cup: rotate by π about x, lift so the tip sits at z = 10,
  // shift so the tip's side is 1 mm from the inner wall (inner radius 22).
  const Mat3 R = Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitX()).toRotationMatrix();
  s.x_trunk = flatten(s.trunk.V, R, Vec3(22.0 - 7.0 - 1.0, 0.0, 195.0 + 10.0));
  s.x_cup = flatten(s.cup.V, Mat3::Identity(), Vec3::Zero());
  s.trunk_nodes = surface_nodes(s.trunk.surface);
  return scenes.emplace(scale, std::move(s)).first->second;
}

/// B's positions with a seeded perturbation of ±0.05 mm (a new one each step).
void perturb(const Eigen::VectorXd& rest, Eigen::VectorXd& x, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (Index k = 0; k < x.size(); ++k) x(k) = rest(k) + u(rng);
}

void BM_TrunkCup(benchmark::State& state) {
  const TrunkCupScene& s = trunk_cup(static_cast<int>(state.range(0)));
  const bool brute = state.range(1) != 0;
  CollisionSurface cup(1, s.cup.surface, s.x_cup);
  const ProximityParams params{2.0, 0.0};
  ContactTracker tracker;
  std::mt19937 rng(2019);
  Eigen::VectorXd x_cup = s.x_cup;
  std::size_t contacts = 0;
  for (auto _ : state) {
    state.PauseTiming();
    perturb(s.x_cup, x_cup, rng);
    state.ResumeTiming();
    cup.update(x_cup);
    ContactList c = brute ? mesh_contacts_brute_force(s.x_trunk, s.trunk_nodes, 0, cup, params)
                          : mesh_contacts(s.x_trunk, s.trunk_nodes, 0, cup, params);
    contacts = tracker.track(std::move(c)).size();
    benchmark::DoNotOptimize(contacts);
  }
  state.counters["contacts"] = static_cast<double>(contacts);
  state.counters["nodes"] = static_cast<double>(s.trunk_nodes.size());
  state.counters["triangles"] = static_cast<double>(s.cup.surface.rows());
}
BENCHMARK(BM_TrunkCup)
    ->ArgsProduct({{1, 2, 4}, {0}})
    ->Args({1, 1})
    ->ArgNames({"scale", "brute_force"})
    ->Unit(benchmark::kMicrosecond);

void BM_PlaneSlope(benchmark::State& state) {
  static const TetMesh ring = generate_mesh(RingParams{}, RingParams::default_size);
  const std::vector<Index> nodes = surface_nodes(ring.surface);
  const double slope = 10.0 * std::numbers::pi / 180.0;
  const PlaneObstacle plane = tilted_plane(Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX(), slope);
  // The wheel stands on the slope: its axis turned to x, then tilted with the slope; its rim 0.5 mm in.
  const Mat3 tilt = Eigen::AngleAxisd(slope, Vec3::UnitX()).toRotationMatrix();
  const Mat3 R = tilt * Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitY()).toRotationMatrix();
  const Eigen::VectorXd x = flatten(ring.V, R, tilt * Vec3(0, 0, RingParams{}.outer_radius - 0.5));
  std::size_t contacts = 0;
  for (auto _ : state) {
    contacts = plane_contacts(x, nodes, 0, plane, ProximityParams{1.0, 0.0}).size();
    benchmark::DoNotOptimize(contacts);
  }
  state.counters["contacts"] = static_cast<double>(contacts);
  state.counters["nodes"] = static_cast<double>(nodes.size());
}
BENCHMARK(BM_PlaneSlope)->Unit(benchmark::kMicrosecond);

void BM_SpheresCup(benchmark::State& state) {
  const TrunkCupScene& s = trunk_cup(1);
  CollisionSurface cup(0, s.cup.surface, s.x_cup);
  // Two fingertips of radius 8 pinching the cup's outer wall (radius 25) at mid-height, 0.5 mm in.
  const SphereObstacle left{Vec3(-25.0 - 8.0 + 0.5, 0, 25), 8.0};
  const SphereObstacle right{Vec3(25.0 + 8.0 - 0.5, 0, 25), 8.0};
  std::mt19937 rng(7);
  Eigen::VectorXd x_cup = s.x_cup;
  std::size_t contacts = 0;
  for (auto _ : state) {
    state.PauseTiming();
    perturb(s.x_cup, x_cup, rng);
    state.ResumeTiming();
    cup.update(x_cup);
    contacts = sphere_contacts(cup, left, ProximityParams{1.0, 0.0}).size() +
               sphere_contacts(cup, right, ProximityParams{1.0, 0.0}).size();
    benchmark::DoNotOptimize(contacts);
  }
  state.counters["contacts"] = static_cast<double>(contacts);
  state.counters["triangles"] = static_cast<double>(s.cup.surface.rows());
}
BENCHMARK(BM_SpheresCup)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace softinv

BENCHMARK_MAIN();
