// Benchmark of scenes/src/runner.cpp: a 10 s study case, trace and metrics included, against real time.
// Targets: dynamic five-bar >= 100x real time, kinematic >= 1000x. Counter x_real_time =
// simulated seconds per wall-clock second.
#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>
#include <variant>

#include "kinhaptics/scenes/runner.h"
#include "kinhaptics/scenes/scene.h"

namespace kinhaptics::scenes {
namespace {

// The hand walks back and forth across each mechanism's workspace (the default geometry) and never
// finishes within the time-out, so every run is exactly 10 s = 10000 ticks of simulated time.
constexpr double kRunTime = 10.0;  // [s]

const Scene& BenchScene() {
  static const Scene scene = [] {
    const char* text = R"(
[scene]
title = "benchmark"
[fivebar]
working_mode = [-1, 1]
[[case]]
name = "sweep"
mechanism = "fivebar"
origin = [0.0, 0.18]
target = [0.05, 0.10]
waypoints = [[0.15, 0.15], [-0.05, 0.15], [0.15, 0.22], [-0.05, 0.22], [0.15, 0.15], [-0.05, 0.15], [0.15, 0.22], [-0.05, 0.22]]
speed = 0.1
timeout = 10.0
[[case]]
name = "sweep"
mechanism = "serial"
origin = [0.25, 0.0]
target = [0.10, 0.22]
waypoints = [[0.0, 0.3], [0.3, 0.1], [0.0, 0.3], [0.3, 0.1], [0.0, 0.3], [0.3, 0.1], [0.0, 0.3], [0.3, 0.1]]
speed = 0.1
timeout = 10.0
)";
    SceneResult r = ParseScene(text, "bench.toml");
    if (auto* e = std::get_if<ParseError>(&r)) {
      std::fprintf(stderr, "%s\n", e->ToString().c_str());
      std::abort();
    }
    return std::get<Scene>(std::move(r));
  }();
  return scene;
}

void BM_RunCase(benchmark::State& state, engine::MechanismKind kind, engine::Behaviour behaviour, bool trace) {
  std::ofstream sink("/dev/null", std::ios::binary);
  RunOptions o;
  o.case_name = "sweep";
  o.mechanism = kind;
  o.behaviour = behaviour;
  o.trace = trace ? &sink : nullptr;
  RunSummary s;
  for (auto _ : state) {
    s = RunCase(BenchScene(), o);
    benchmark::DoNotOptimize(s.path_length_m);
  }
  if (s.ticks != static_cast<std::uint64_t>(kRunTime * 1000) || s.reached) {
    state.SkipWithError("the benchmark case did not run its full 10 s");
  }
  state.counters["x_real_time"] =
      benchmark::Counter(kRunTime * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["ticks"] = static_cast<double>(s.ticks);
}

BENCHMARK_CAPTURE(BM_RunCase, fivebar_dynamic_trace, engine::MechanismKind::kFiveBar, engine::Behaviour::kDynamic, true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RunCase, fivebar_kinematic_trace, engine::MechanismKind::kFiveBar, engine::Behaviour::kKinematic,
                  true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RunCase, serial_dynamic_trace, engine::MechanismKind::kSerial, engine::Behaviour::kDynamic, true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RunCase, serial_kinematic_trace, engine::MechanismKind::kSerial, engine::Behaviour::kKinematic,
                  true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RunCase, fivebar_dynamic_notrace, engine::MechanismKind::kFiveBar, engine::Behaviour::kDynamic,
                  false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RunCase, fivebar_kinematic_notrace, engine::MechanismKind::kFiveBar, engine::Behaviour::kKinematic,
                  false)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace kinhaptics::scenes

BENCHMARK_MAIN();
