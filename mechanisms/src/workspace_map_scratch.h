#pragma once
// Private to mechanisms/: what MapBuilder keeps between maps (MapBuilder::Scratch) and the types its passes
// share. The passes live by concern: the fields in map_fields.cpp (Build), marching squares and stitching in
// map_contours.cpp (Contour, Stitch), labelling in map_labelling.cpp (Label, the union-find, RadixSort).
// Build and Contour are templates over the models of map_fields.h, instantiated in their own files for the
// four models (serial or five-bar, with or without joint limits).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "kinhaptics/mechanisms/workspace_map.h"

namespace kinhaptics::mechanisms {
namespace internal {

// What a job's curve is: its kind, mode (-1 for the union's reach) and joint (-1 unless a joint limit).
struct JobInfo {
  CurveKind kind;
  int mode;
  int joint;
};

struct Segment {
  int job;
  std::int64_t edge[2];
  Eigen::Vector2d p[2];
};

// A segment end for stitching, packed so that it sorts as (key, seg_end): key = job * edges + edge in the
// high 32 bits (below 21 * 2 * 4096 * 4095 < 2^32), seg_end = segment * 2 + end in the low 32 bits.
using EndRecord = std::uint64_t;
inline EndRecord PackEnd(std::int64_t key, int seg_end) {
  return static_cast<std::uint64_t>(key) << 32 | static_cast<std::uint32_t>(seg_end);
}
inline std::int64_t EndKey(EndRecord r) { return static_cast<std::int64_t>(r >> 32); }
inline int EndSegEnd(EndRecord r) { return static_cast<int>(r & 0xffffffffu); }

// A refined curve point on an edge, cached: both squares sharing the edge refine it alike (same corners,
// same orientation), so the second one reuses the first one's result.
struct RefineEntry {
  std::int64_t key = -1;  // job * edges + edge
  std::uint32_t generation = 0;
  Eigen::Vector2d p{0, 0};
};
constexpr int kRefineCacheBits = 12;

struct Run {
  int start, end;  // columns [start, end)
  int key;
  int label;
};

// Keeps room for half as much again, so that the next Recompute at the same size (a slider moved a little:
// a few more curve points, runs or aspects) does not allocate.
template <class T>
void Headroom(std::vector<T>& v) {
  if (v.capacity() < v.size() + v.size() / 2) v.reserve(2 * v.size());
}

// Sorts v ascending (as std::sort would: the values are distinct) by LSD radix on bytes; tmp is its buffer.
void RadixSort(std::vector<std::uint64_t>& v, std::vector<std::uint64_t>& tmp);

}  // namespace internal

struct MapBuilder::Scratch {
  CellVector<std::uint32_t> bits;    // per cell: bit job = field(job) >= 0
  CellVector<std::uint8_t> keys[4];  // per mode and cell: aspect key (0 none, 1 / 2 assembly +/-)
  std::vector<internal::Segment> segments;
  std::vector<internal::EndRecord> ends;
  std::vector<internal::EndRecord> ends_tmp;        // radix sort buffer
  std::vector<internal::RefineEntry> refine_cache;  // direct-mapped, valid when generation matches
  std::uint32_t refine_generation = 0;
  std::vector<int> partner;  // seg_end -> seg_end, -1 open
  std::vector<std::uint8_t> visited;
  std::vector<internal::Run> runs;
  std::vector<int> row_begin;
  std::vector<int> parent;
  std::vector<int> size;  // cells of a root's component
  std::vector<int> label_of_root;

  template <class Model>
  void Build(const Model& model, const MapBox& box, int nx, int ny, WorkspaceMap* map);

 private:
  template <class Model>
  void Contour(const Model& model, WorkspaceMap* map);
  void Stitch(WorkspaceMap* map, internal::JobInfo (*job_info)(int));
  void Label(WorkspaceMap* map, int mode);
};

}  // namespace kinhaptics::mechanisms
