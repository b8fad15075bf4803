#include "kinhaptics/mechanisms/workspace_map.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "map_fields.h"
#include "workspace_map_scratch.h"

// The public API of workspace_map.h. The passes that build a map are in map_fields.cpp, map_contours.cpp and
// map_labelling.cpp (see workspace_map_scratch.h).
namespace kinhaptics::mechanisms {

using internal::FiveBarModel;
using internal::SerialModel;

namespace {

constexpr int kMaxCellsPerSide = 4096;

void CheckGrid(const MapBox& box, int nx, int ny) {
  std::ostringstream os;
  if (nx < 2 || ny < 2 || nx > kMaxCellsPerSide || ny > kMaxCellsPerSide) {
    os << "map size must be within [2, " << kMaxCellsPerSide << "] cells per side, got " << nx << " x " << ny;
    throw std::invalid_argument(os.str());
  }
  if (!box.min_W.allFinite() || !box.max_W.allFinite() || !(box.min_W.x() < box.max_W.x()) ||
      !(box.min_W.y() < box.max_W.y())) {
    os << "map box needs finite min < max, got min (" << box.min_W.x() << ", " << box.min_W.y() << ") max ("
       << box.max_W.x() << ", " << box.max_W.y() << ")";
    throw std::invalid_argument(os.str());
  }
}

// Checks the linkage and the grid (allocates only when invalid), then builds the map with the linkage's model,
// Model<true> when a joint limit is enabled (without limits the limit fields are constant and skipped).
template <template <bool> class Model, class Linkage>
void ValidateAndBuild(MapBuilder::Scratch& scratch, const Linkage& linkage, const MapBox& box, int nx, int ny,
                      WorkspaceMap* map) {
  assert(map != nullptr);
  ValidateOrThrow(linkage);
  CheckGrid(box, nx, ny);
  if (linkage.limits[0].enabled || linkage.limits[1].enabled) {
    scratch.Build(Model<true>(linkage), box, nx, ny, map);
  } else {
    scratch.Build(Model<false>(linkage), box, nx, ny, map);
  }
}

}  // namespace

const char* ToString(CurveKind kind) {
  switch (kind) {
    case CurveKind::kSerialSingularity:
      return "serial_singularity";
    case CurveKind::kParallelSingularity:
      return "parallel_singularity";
    case CurveKind::kJointLimit:
      return "joint_limit";
    case CurveKind::kReachBoundary:
      return "reach_boundary";
  }
  return "serial_singularity";
}

MapBox DefaultBox(const SerialArm& arm) {
  const double r = 1.05 * (arm.l1 + arm.l2);
  return MapBox{{-r, -r}, {r, r}};
}

MapBox DefaultBox(const FiveBar& fb) {
  const double r1 = fb.l1 + fb.l3, r2 = fb.l2 + fb.l4;
  const double xmin = std::max(-r1, fb.l0 - r2), xmax = std::min(r1, fb.l0 + r2);
  const double ymax = std::min(r1, r2);
  const double cx = 0.5 * (xmin + xmax);
  const double half = 1.05 * std::max(0.5 * (xmax - xmin), ymax);
  return MapBox{{cx - half, -half}, {cx + half, half}};
}

int WorkspaceMap::CellOf(const Eigen::Vector2d& p_W) const {
  if (nx <= 0 || ny <= 0 || !p_W.allFinite()) return -1;
  const double fx = (p_W.x() - box.min_W.x()) / dx, fy = (p_W.y() - box.min_W.y()) / dy;
  if (!(fx >= 0.0 && fy >= 0.0 && fx < nx && fy < ny)) return -1;
  return static_cast<int>(fy) * nx + static_cast<int>(fx);
}

int WorkspaceMap::AspectCount(int mode) const {
  return static_cast<int>(
      std::count_if(aspects.begin(), aspects.end(), [mode](const Aspect& a) { return a.mode == mode; }));
}

MapBuilder::MapBuilder() : scratch_(std::make_unique<Scratch>()) {}
MapBuilder::~MapBuilder() = default;
MapBuilder::MapBuilder(MapBuilder&&) noexcept = default;
MapBuilder& MapBuilder::operator=(MapBuilder&&) noexcept = default;

void MapBuilder::Recompute(const SerialArm& arm, const MapBox& box, int nx, int ny, WorkspaceMap* map) {
  ValidateAndBuild<SerialModel>(*scratch_, arm, box, nx, ny, map);
}

void MapBuilder::Recompute(const FiveBar& fb, const MapBox& box, int nx, int ny, WorkspaceMap* map) {
  ValidateAndBuild<FiveBarModel>(*scratch_, fb, box, nx, ny, map);
}

WorkspaceMap ComputeMap(const SerialArm& arm, const MapBox& box, int nx, int ny) {
  WorkspaceMap map;
  MapBuilder().Recompute(arm, box, nx, ny, &map);
  return map;
}

WorkspaceMap ComputeMap(const FiveBar& fb, const MapBox& box, int nx, int ny) {
  WorkspaceMap map;
  MapBuilder().Recompute(fb, box, nx, ny, &map);
  return map;
}

}  // namespace kinhaptics::mechanisms
