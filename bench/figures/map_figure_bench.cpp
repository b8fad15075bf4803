// Benchmark of the `map` verb's cost: a 1024 x 1024 index map computed (the map itself: with
// MapBuilder's warm buffers, and one-shot into fresh ones as the verb does) against the same map drawn with
// its legend, axes and title and written as PNG / SVG / PDF (WriteMapFigure), and the verb's work (one-shot
// map, then the PNG). Target: map and PNG together in at most 2x the time the map itself takes.
#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "kinhaptics/figures/map_image.h"
#include "kinhaptics/figures/png_file.h"
#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/serial_arm.h"
#include "kinhaptics/mechanisms/workspace_map.h"

namespace kinhaptics::figures {
namespace {

namespace mech = kinhaptics::mechanisms;

mech::FiveBar FiveBar() { return mech::FiveBar{}; }  // 0.1, 0.12, 0.12, 0.16, 0.16 m
mech::SerialArm Serial() {
  mech::SerialArm arm;
  arm.l1 = 0.2;
  arm.l2 = 0.15;
  return arm;
}

// Minor page faults so far: fresh pages cost as much as the work on them here (BENCHMARKS.md).
double MinorFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_minflt);
}

// Reports the page faults per iteration of the loop that started after `before` faults.
void CountFaults(benchmark::State& state, double before) {
  state.counters["faults"] = benchmark::Counter(MinorFaults() - before, benchmark::Counter::kAvgIterations);
}

std::string OutPath(const char* ext) {
  return (std::filesystem::temp_directory_path() / (std::string("kinhaptics_map_bench.") + ext)).string();
}

template <class M>
void Map(benchmark::State& state, const M& m) {
  const int n = static_cast<int>(state.range(0));
  mech::MapBuilder builder;
  mech::WorkspaceMap map;
  const double faults = MinorFaults();
  for (auto _ : state) {
    builder.Recompute(m, mech::DefaultBox(m), n, n, &map);
    benchmark::DoNotOptimize(map.curves.data());
  }
  CountFaults(state, faults);
}

// What the verb does: one map into fresh buffers.
template <class M>
void MapOneShot(benchmark::State& state, const M& m) {
  const int n = static_cast<int>(state.range(0));
  const double faults = MinorFaults();
  for (auto _ : state) {
    const mech::WorkspaceMap map = mech::ComputeMap(m, mech::DefaultBox(m), n, n);
    benchmark::DoNotOptimize(map.curves.data());
  }
  CountFaults(state, faults);
}

template <class M>
void Figure(benchmark::State& state, const M& m, const char* ext) {
  const int n = static_cast<int>(state.range(0));
  const mech::WorkspaceMap map = mech::ComputeMap(m, mech::DefaultBox(m), n, n);
  MapImageOptions opt;
  opt.index = map.mechanism == mech::MechanismKind::kSerial ? MapIndex::kJ : MapIndex::kProduct;
  opt.title = "benchmark";
  const std::string path = OutPath(ext);
  const double faults = MinorFaults();
  for (auto _ : state) {
    if (auto e = WriteMapFigure(map, opt, path)) state.SkipWithError(e->c_str());
  }
  CountFaults(state, faults);
  std::filesystem::remove(path);
}

template <class M>
void Verb(benchmark::State& state, const M& m) {
  const int n = static_cast<int>(state.range(0));
  MapImageOptions opt;
  opt.title = "benchmark";
  const std::string path = OutPath("png");
  const double faults = MinorFaults();
  for (auto _ : state) {
    const mech::WorkspaceMap map = mech::ComputeMap(m, mech::DefaultBox(m), n, n);
    opt.index = map.mechanism == mech::MechanismKind::kSerial ? MapIndex::kJ : MapIndex::kProduct;
    if (auto e = WriteMapFigure(map, opt, path)) state.SkipWithError(e->c_str());
  }
  CountFaults(state, faults);
  std::filesystem::remove(path);
}

void BM_FiveBarMap(benchmark::State& s) { Map(s, FiveBar()); }
void BM_FiveBarMapOneShot(benchmark::State& s) { MapOneShot(s, FiveBar()); }
void BM_SerialMapOneShot(benchmark::State& s) { MapOneShot(s, Serial()); }
void BM_SerialMapVerbPng(benchmark::State& s) { Verb(s, Serial()); }
void BM_FiveBarFigurePng(benchmark::State& s) { Figure(s, FiveBar(), "png"); }
void BM_FiveBarFigureSvg(benchmark::State& s) { Figure(s, FiveBar(), "svg"); }
void BM_FiveBarFigurePdf(benchmark::State& s) { Figure(s, FiveBar(), "pdf"); }
void BM_FiveBarMapVerbPng(benchmark::State& s) { Verb(s, FiveBar()); }
void BM_SerialMap(benchmark::State& s) { Map(s, Serial()); }
void BM_SerialFigurePng(benchmark::State& s) { Figure(s, Serial(), "png"); }

// The PNG encoder alone (Up filter and libdeflate's level 1) over the serial 1024 x 1024 index map's cells, the
// part of its figure that takes most of the scanlines: what any figure of that size pays for its encoding.
void BM_SerialMapCellsPngEncode(benchmark::State& s) {
  const int n = static_cast<int>(s.range(0));
  const mech::SerialArm arm = Serial();
  const mech::WorkspaceMap map = mech::ComputeMap(arm, mech::DefaultBox(arm), n, n);
  MapImageOptions opt;
  opt.layer = MapLayer::kIndex;
  opt.index = MapIndex::kJ;
  const std::vector<std::uint32_t> px = MapPanelPixels(map, opt, -1);
  std::string png;
  for (auto _ : s) {
    if (auto e = EncodePngXrgb(n, n, reinterpret_cast<const std::uint8_t*>(px.data()), 4 * static_cast<std::size_t>(n),
                               &png)) {
      s.SkipWithError(e->c_str());
      break;
    }
    benchmark::DoNotOptimize(png.data());
  }
  s.counters["png_bytes"] = static_cast<double>(png.size());
}

BENCHMARK(BM_FiveBarMap)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FiveBarMapOneShot)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FiveBarFigurePng)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FiveBarFigureSvg)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FiveBarFigurePdf)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FiveBarMapVerbPng)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SerialMap)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SerialMapOneShot)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SerialFigurePng)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SerialMapCellsPngEncode)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SerialMapVerbPng)->Arg(1024)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace kinhaptics::figures

BENCHMARK_MAIN();
