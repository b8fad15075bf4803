#pragma once
/// Workspace maps on a Cartesian grid (paper Figs. 2, 5, 6, 7): reachability and indices per mode (serial
/// posture, five-bar working mode), singularity / joint-limit / reachability curves as polylines (marching
/// squares) and the aspects as labelled connected components. Cell (i, j) is row-major at k = j * nx + i,
/// its centre at box.min_W + ((i + 0.5) dx, (j + 0.5) dy); j grows with y.
///
/// Serial modes: [0] posture +1, [1] posture -1. Five-bar modes: kWorkingModes order (+,+), (+,-), (-,+), (-,-).
/// A cell is reachable in a mode when the mode's inverse solution exists and lies within the joint limits.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "kinhaptics/mechanisms/cell_buffer.h"
#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/linkage.h"
#include "kinhaptics/mechanisms/serial_arm.h"

namespace kinhaptics::mechanisms {

/// Axis-aligned box of the plane of W [m].
struct MapBox {
  Eigen::Vector2d min_W{-0.4, -0.4};
  Eigen::Vector2d max_W{0.4, 0.4};
};

/// A square box covering the whole workspace without limits (disk l1 + l2), with a 5 % margin.
MapBox DefaultBox(const SerialArm& arm);
/// A square box covering disk(A1, l1 + l3) intersected with disk(A2, l2 + l4), with a 5 % margin.
MapBox DefaultBox(const FiveBar& fb);
/// The box of the linkage's mechanism (defined in linkage.cpp).
MapBox DefaultBox(const Linkage& l);

/// What a curve is. Type-1 is det J = 0 (serial arm) or det B = 0, a leg stretched or folded (five-bar);
/// type-2 is det A = 0, the distal links aligned (five-bar only).
enum class CurveKind : std::uint8_t { kSerialSingularity, kParallelSingularity, kJointLimit, kReachBoundary };
const char* ToString(CurveKind kind);

/// A polyline: points [begin, end) of WorkspaceMap::curve_points [m].
struct Curve {
  CurveKind kind = CurveKind::kSerialSingularity;
  int mode = -1;   ///< mode index it belongs to; -1 for the boundary of the union of the modes
  int joint = -1;  ///< joint (0, 1) of a joint-limit curve, leg (0, 1) of a five-bar type-1 curve; else -1
  int begin = 0, end = 0;
  bool closed = false;  ///< last point joins the first
};

/// 4-connected components of less than this area [m^2] are in no aspect (aspect -1): the tip of a thin wedge
/// or sliver between two curves, narrower than a cell, falls apart into such pieces. An area, not a cell
/// count, so that the aspect count does not change with the grid (1 cm^2: 2.5 cells of a 128-cell map of
/// the default serial box, 650 cells at 2048).
inline constexpr double kMinAspectArea = 4e-4;

/// One aspect: a 4-connected set of cells of one mode, within the limits, where no determinant vanishes or
/// changes sign (serial: sin t2; five-bar: sin(t3 - t1), sin(t4 - t2), sin(t4 - t3)).
struct Aspect {
  int mode = 0;           ///< mode index
  int assembly_mode = 1;  ///< five-bar sign sin(t4 - t3), constant in an aspect; serial +1
  int cells = 0;          ///< number of cells
  double area = 0;        ///< cells * dx * dy [m^2]
  int seed_cell = 0;      ///< first cell in scan order
};

/// Per-mode fields, one entry per cell (nx * ny); indices are 0 where the mode is unreachable.
struct ModeFields {
  CellVector<std::uint8_t> reachable;  ///< 1 when the mode's inverse solution exists within the limits
  CellVector<float> index;             ///< the aspect index: serial index_j = |sin t2|; five-bar index_a * index_b
  CellVector<float> index_a;           ///< five-bar |sin(t4 - t3)|; empty for the serial arm
  CellVector<float> limit_index;       ///< joint-limit index in [0, 1] (max over the joints)
  CellVector<std::int8_t> assembly;    ///< five-bar sign sin(t4 - t3), serial +1; 0 where unreachable
  CellVector<std::int32_t> aspect;     ///< index into WorkspaceMap::aspects; -1 outside every aspect
};

/// A computed map. Parameters (the mechanism) stay apart: the map keeps only what the grid shows.
struct WorkspaceMap {
  MechanismKind mechanism = MechanismKind::kSerial;
  MapBox box;
  int nx = 0, ny = 0;
  double dx = 0, dy = 0;                   ///< cell size [m]
  std::vector<ModeFields> modes;           ///< 2 (serial) or 4 (five-bar)
  CellVector<std::uint8_t> reachable_any;  ///< union over the modes
  CellVector<float> index_b;    ///< five-bar |sin(t3 - t1) sin(t4 - t2)| (the same in every mode); serial empty
  std::vector<Aspect> aspects;  ///< ordered by mode, then by first cell in scan order
  std::vector<Curve> curves;
  std::vector<Eigen::Vector2d> curve_points;  ///< [m]

  int Cells() const { return nx * ny; }
  Eigen::Vector2d CellCenter(int i, int j) const {
    return {box.min_W.x() + (i + 0.5) * dx, box.min_W.y() + (j + 0.5) * dy};
  }
  /// Cell k containing p_W, or -1 outside the box.
  int CellOf(const Eigen::Vector2d& p_W) const;
  /// Number of aspects of one mode.
  int AspectCount(int mode) const;
};

/// Builds maps, keeping every buffer (its own and the map's) between calls: once warmed up at a size,
/// Recompute does not allocate, so a GUI can call it every frame. Throws std::invalid_argument for invalid
/// parameters, an empty box or nx, ny outside [2, 8192].
class MapBuilder {
 public:
  void Recompute(const SerialArm& arm, const MapBox& box, int nx, int ny, WorkspaceMap* map);
  void Recompute(const FiveBar& fb, const MapBox& box, int nx, int ny, WorkspaceMap* map);

  MapBuilder();
  ~MapBuilder();
  MapBuilder(MapBuilder&&) noexcept;
  MapBuilder& operator=(MapBuilder&&) noexcept;

  struct Scratch;  // defined in src/workspace_map_scratch.h

 private:
  std::unique_ptr<Scratch> scratch_;
};

/// builder.Recompute for the linkage's mechanism (defined in linkage.cpp).
void Recompute(MapBuilder& builder, const Linkage& l, const MapBox& box, int nx, int ny, WorkspaceMap* map);

/// The definer of a rendering mode at cell k of a mode's fields, 0 where the mode does not reach: inside
/// serial index_j, five-bar index_a; outside (1 - limit index), five-bar times index_b; composed their
/// product (defined in linkage.cpp).
double CellDefiner(const WorkspaceMap& map, int mode, int k, RenderingMode rendering);

/// One-shot conveniences (allocate a fresh map).
WorkspaceMap ComputeMap(const SerialArm& arm, const MapBox& box, int nx, int ny);
WorkspaceMap ComputeMap(const FiveBar& fb, const MapBox& box, int nx, int ny);
/// The map of the linkage's mechanism (defined in linkage.cpp).
WorkspaceMap ComputeMap(const Linkage& l, const MapBox& box, int nx, int ny);

}  // namespace kinhaptics::mechanisms
