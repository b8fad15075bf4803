// The full workspace map (all modes, all indices, curves, aspects labelled) recomputed into reused buffers,
// as the GUI's sliders do every frame. Target: <= 4 ms at 256 x 256, <= 60 ms at 1024 x 1024.
#include <benchmark/benchmark.h>

#include "kinhaptics/mechanisms/workspace_map.h"

namespace mech = kinhaptics::mechanisms;

namespace {

template <class Mechanism>
void RunMap(benchmark::State& state, const Mechanism& mech_params) {
  const int n = static_cast<int>(state.range(0));
  mech::MapBuilder builder;
  mech::WorkspaceMap map;
  const mech::MapBox box = mech::DefaultBox(mech_params);
  builder.Recompute(mech_params, box, n, n, &map);  // warm-up: buffers sized
  for (auto _ : state) {
    builder.Recompute(mech_params, box, n, n, &map);
    benchmark::DoNotOptimize(map.aspects.data());
  }
  state.counters["aspects"] = static_cast<double>(map.aspects.size());
  state.counters["curves"] = static_cast<double>(map.curves.size());
  state.counters["ns_per_cell"] = benchmark::Counter(
      static_cast<double>(n) * n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_SerialMap(benchmark::State& state) { RunMap(state, mech::SerialArm{}); }
void BM_SerialMapJointLimits(benchmark::State& state) {
  mech::SerialArm arm;
  arm.limits[0] = {true, -mech::kPi / 2, mech::kPi / 2};
  arm.limits[1] = {true, -2.5, 2.5};
  RunMap(state, arm);
}
void BM_FiveBarMap(benchmark::State& state) { RunMap(state, mech::FiveBar{}); }
void BM_FiveBarMapJointLimits(benchmark::State& state) {
  mech::FiveBar fb;
  fb.limits[0] = {true, 0.0, mech::kPi};
  fb.limits[1] = {true, 0.0, mech::kPi};
  RunMap(state, fb);
}

BENCHMARK(BM_SerialMap)->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SerialMapJointLimits)->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FiveBarMap)->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FiveBarMapJointLimits)->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
