// Cost of one coupled step (coupler + indices + friction + Bullet) per mechanism and behaviour, beside
// Bullet's bare step of the same model and Bullet's whole stepSimulation pipeline. Run by hand: engine_bench (see
// BENCHMARKS.md).
#include <benchmark/benchmark.h>

#include <cmath>

#include "kinhaptics/engine/simulation.h"
#include "multibody_model.h"
#include "simulation_internal.h"

namespace kinhaptics::engine {
namespace {

// range(0): 0 serial, 1 five-bar; range(1): 0 no stops, 1 a stop on each actuated joint that the drag hits,
// 2 three obstacles, one of which the drag pushes E onto for a quarter of each turn (E slides on its rim),
// 3 the same with collide_links (the links collide too).
SimulationParams BenchParams(const benchmark::State& state, Behaviour behaviour) {
  SimulationParams p;
  p.linkage =
      kinhaptics::mechanisms::DefaultLinkage(state.range(0) == 0 ? MechanismKind::kSerial : MechanismKind::kFiveBar);
  p.behaviour = behaviour;
  p.friction.f1 = 0.9;  // the friction overlay is active over most of the path
  if (state.range(1) >= 2) {
    // The proxy circles m = E0 - (2 cm, 0) at 2 cm (ProxyAt); the disc below m covers the circle's lowest
    // part (sin theta < -0.75); two more discs lie outside the workspace.
    const Eigen::Vector2d e0 = Simulation(p).state().p_WE, m = e0 - Eigen::Vector2d(0.02, 0.0);
    p.obstacles.count = 3;
    p.obstacles.discs[0] = {m - Eigen::Vector2d(0.0, 0.03), 0.02};
    p.obstacles.discs[1] = {{0.6, 0.6}, 0.05};
    p.obstacles.discs[2] = {{-0.6, 0.6}, 0.05};
    p.obstacles.collide_links = state.range(1) == 3;
    return p;
  }
  if (state.range(1) != 0) {
    Simulation probe(p);
    const Eigen::Vector2d q = probe.state().q;
    for (int i = 0; i < 2; ++i) {
      auto& lim = kinhaptics::engine::Kind(p) == MechanismKind::kSerial
                      ? std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).limits[i]
                      : std::get<kinhaptics::mechanisms::FiveBar>(p.linkage).limits[i];
      lim = {true, q[i] - 0.05, q[i] + 0.05};
    }
  }
  return p;
}

void Label(benchmark::State& state) {
  const char* extra[] = {"", " with stops", " with obstacles", " with obstacles, collide_links"};
  state.SetLabel(std::string(state.range(0) == 0 ? "serial" : "fivebar") + extra[state.range(1)]);
}

// The proxy circles 2 cm around the start pose at 1 Hz (0.13 m/s).
StepInput ProxyAt(const Eigen::Vector2d& c, int i) {
  const double t = i * 1e-3, w = 2.0 * M_PI, r = 0.02;
  return {c + r * Eigen::Vector2d(std::cos(w * t) - 1.0, std::sin(w * t)),
          r * w * Eigen::Vector2d(-std::sin(w * t), std::cos(w * t)), true};
}

void CoupledStep(benchmark::State& state, Behaviour behaviour) {
  Simulation sim(BenchParams(state, behaviour));
  const Eigen::Vector2d c = sim.state().p_WE;
  int i = 0;
  double contacts = 0;
  for (auto _ : state) {
    const StepOutput& out = sim.Step(ProxyAt(c, ++i));
    benchmark::DoNotOptimize(out.f_coupler_W);
    contacts += out.obstacle_contact >= 0 ? 1.0 : 0.0;
    if (i == 100000) i = 0;
  }
  // The fraction of steps with E (or a link) on an obstacle.
  state.counters["contact"] = benchmark::Counter(contacts, benchmark::Counter::kAvgIterations);
  Label(state);
}

void BM_CoupledStepKinematic(benchmark::State& state) { CoupledStep(state, Behaviour::kKinematic); }
void BM_CoupledStepDynamic(benchmark::State& state) { CoupledStep(state, Behaviour::kDynamic); }

// The dynamic coupled step again, with the time inside Bullet's stepSimulation measured in the same loop
// (same states, same forces): counters bullet_ns per step and the rest, coupler + indices + friction
// (the two clock reads, ~50 ns, add to the total here).
void BM_CoupledStepDynamicSplit(benchmark::State& state) {
  Simulation sim(BenchParams(state, Behaviour::kDynamic));
  internal::MultibodyModel* model = internal::GetMultibodyModel(sim);
  const Eigen::Vector2d c = sim.state().p_WE;
  int i = 0;
  model->SetStepTiming(true);
  for (auto _ : state) {
    const StepOutput& out = sim.Step(ProxyAt(c, ++i));
    benchmark::DoNotOptimize(out.f_coupler_W);
    if (i == 100000) i = 0;
  }
  state.counters["bullet_ns"] = benchmark::Counter(model->StepSeconds() * 1e9, benchmark::Counter::kAvgIterations);
  Label(state);
}

// Bullet's bare stepSimulation of the same model, driven by the same proxy through the coupled step every
// 20th step (outside the timing) so that it moves through the same states and stops.
void BM_BareBulletStep(benchmark::State& state) {
  Simulation sim(BenchParams(state, Behaviour::kDynamic));
  internal::MultibodyModel* model = internal::GetMultibodyModel(sim);
  const Eigen::Vector2d c = sim.state().p_WE;
  int i = 0;
  for (auto _ : state) {
    model->BareStep();
    if (++i % 20 == 0) {
      state.PauseTiming();
      sim.Step(ProxyAt(c, i));
      state.ResumeTiming();
    }
    if (i == 100000) i = 0;
  }
  Label(state);
}

// Bullet's whole stepSimulation of the same model (collision detection, islands and all, which the bare
// step skips where nothing can collide), driven like BM_BareBulletStep.
void BM_BulletPipelineStep(benchmark::State& state) {
  Simulation sim(BenchParams(state, Behaviour::kDynamic));
  internal::MultibodyModel* model = internal::GetMultibodyModel(sim);
  const Eigen::Vector2d c = sim.state().p_WE;
  int i = 0;
  for (auto _ : state) {
    model->PipelineStep();
    if (++i % 20 == 0) {
      state.PauseTiming();
      sim.Step(ProxyAt(c, i));
      state.ResumeTiming();
    }
    if (i == 100000) i = 0;
  }
  Label(state);
}

// Kinematic five-bar pressed against its parallel singularity (a wall in that behaviour): the proxy waits
// across it, moving 1 cm up and down along it; E slides on the wall (Newton projection each step).
void BM_CoupledStepKinematicAtParallelSingularity(benchmark::State& state) {
  SimulationParams p;
  p.linkage = kinhaptics::mechanisms::DefaultLinkage(MechanismKind::kFiveBar);
  Simulation sim(p);
  const Eigen::Vector2d s = sim.state().p_WE, a(0.0, 0.125);
  for (int i = 1; i <= 1000; ++i) sim.Step({s + (i / 1000.0) * (a - s), {0, 0}, true});
  for (int i = 1; i <= 1000; ++i) sim.Step({Eigen::Vector2d(-0.14 * i / 1000.0, 0.125), {0, 0}, true});
  int i = 0;
  for (auto _ : state) {
    const StepOutput& out = sim.Step({Eigen::Vector2d(-0.14, 0.125 + 0.01 * std::sin(1e-3 * ++i)), {0, 0}, true});
    benchmark::DoNotOptimize(out.f_coupler_W);
  }
  state.SetLabel(sim.state().clamped ? "fivebar clamped on the wall" : "fivebar NOT clamped");
}
BENCHMARK(BM_CoupledStepKinematicAtParallelSingularity);

void Args(benchmark::internal::Benchmark* b) {
  b->Args({0, 0})->Args({0, 1})->Args({0, 2})->Args({0, 3})->Args({1, 0})->Args({1, 1})->Args({1, 2})->Args({1, 3});
}

BENCHMARK(BM_CoupledStepKinematic)->Apply(Args);
BENCHMARK(BM_CoupledStepDynamic)->Apply(Args);
BENCHMARK(BM_CoupledStepDynamicSplit)->Apply(Args);
BENCHMARK(BM_BareBulletStep)->Apply(Args);
BENCHMARK(BM_BulletPipelineStep)->Apply(Args);

}  // namespace
}  // namespace kinhaptics::engine

BENCHMARK_MAIN();
