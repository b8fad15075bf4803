// Direct and inverse kinematics per call: the per-mode functions of serial_arm.h / five_bar.h and the
// all-modes ones of fast_kinematics.h. Target: all four five-bar working modes together <= 100 ns.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "kinhaptics/mechanisms/fast_atan2.h"
#include "kinhaptics/mechanisms/fast_kinematics.h"
#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/serial_arm.h"

namespace mech = kinhaptics::mechanisms;

namespace {

// Points (or angles) cycled through so that the branch predictor cannot learn one input.
std::vector<Eigen::Vector2d> Inputs(double lo_x, double hi_x, double lo_y, double hi_y) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> ux(lo_x, hi_x), uy(lo_y, hi_y);
  std::vector<Eigen::Vector2d> v(1024);
  for (auto& p : v) p = {ux(rng), uy(rng)};
  return v;
}

const std::vector<Eigen::Vector2d>& SerialPoints() {
  static const auto v = Inputs(-0.3, 0.3, -0.3, 0.3);
  return v;
}
const std::vector<Eigen::Vector2d>& FiveBarPoints() {
  static const auto v = Inputs(-0.1, 0.2, 0.05, 0.22);  // mostly inside the workspace
  return v;
}
const std::vector<Eigen::Vector2d>& Angles() {
  static const auto v = Inputs(0.5, 2.0, 0.5, 2.0);
  return v;
}

void BM_SerialDirect(benchmark::State& state) {
  const mech::SerialArm arm;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(mech::EndEffectorPosition(arm, Angles()[i++ & 1023]));
  }
}
BENCHMARK(BM_SerialDirect);

void BM_SerialInverseBothPosturesTwoCalls(benchmark::State& state) {
  const mech::SerialArm arm;
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector2d& p = SerialPoints()[i++ & 1023];
    benchmark::DoNotOptimize(mech::SolveInverse(arm, p, 1));
    benchmark::DoNotOptimize(mech::SolveInverse(arm, p, -1));
  }
}
BENCHMARK(BM_SerialInverseBothPosturesTwoCalls);

void BM_SerialInverseBoth(benchmark::State& state) {
  const mech::SerialArm arm;
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(mech::SolveInverseBoth(arm, SerialPoints()[i++ & 1023]));
}
BENCHMARK(BM_SerialInverseBoth);

void BM_FiveBarDirectBothAssemblyModesTwoCalls(benchmark::State& state) {
  const mech::FiveBar fb;
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector2d& q = Angles()[i++ & 1023];
    benchmark::DoNotOptimize(mech::SolveDirect(fb, q, 1));
    benchmark::DoNotOptimize(mech::SolveDirect(fb, q, -1));
  }
}
BENCHMARK(BM_FiveBarDirectBothAssemblyModesTwoCalls);

void BM_FiveBarDirectBoth(benchmark::State& state) {
  const mech::FiveBar fb;
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(mech::SolveDirectBoth(fb, Angles()[i++ & 1023]));
}
BENCHMARK(BM_FiveBarDirectBoth);

void BM_FiveBarInverseFourModesFourCalls(benchmark::State& state) {
  const mech::FiveBar fb;
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector2d& p = FiveBarPoints()[i++ & 1023];
    for (const auto& m : mech::kWorkingModes) benchmark::DoNotOptimize(mech::SolveInverse(fb, p, m));
  }
}
BENCHMARK(BM_FiveBarInverseFourModesFourCalls);

void BM_FiveBarInverseAll(benchmark::State& state) {
  const mech::FiveBar fb;
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(mech::SolveInverseAll(fb, FiveBarPoints()[i++ & 1023]));
}
BENCHMARK(BM_FiveBarInverseAll);

// One atan2 per iteration, over points in all four quadrants: glibc's against fast_atan2.h's.
void BM_StdAtan2(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector2d& p = SerialPoints()[i++ & 1023];
    benchmark::DoNotOptimize(std::atan2(p.y(), p.x()));
  }
}
BENCHMARK(BM_StdAtan2);

void BM_FastAtan2(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector2d& p = SerialPoints()[i++ & 1023];
    benchmark::DoNotOptimize(mech::Atan2(p.y(), p.x()));
  }
}
BENCHMARK(BM_FastAtan2);

}  // namespace

BENCHMARK_MAIN();
