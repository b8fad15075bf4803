// The workspace map's aspects: the connected regions of equal aspect key per mode, labelled by runs and a
// union-find; and the radix sort that the stitching of curves sorts segment ends with.
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "workspace_map_scratch.h"

namespace kinhaptics::mechanisms {
namespace internal {

// LSD radix on bytes, skipping the bytes all values share.
void RadixSort(std::vector<std::uint64_t>& v, std::vector<std::uint64_t>& tmp) {
  const std::size_t n = v.size();
  if (n < 2) return;
  tmp.resize(n);
  std::array<std::array<std::uint32_t, 256>, 8> count{};
  for (const std::uint64_t x : v) {
    for (int d = 0; d < 8; ++d) ++count[d][(x >> (8 * d)) & 0xffu];
  }
  std::uint64_t* src = v.data();
  std::uint64_t* dst = tmp.data();
  for (int d = 0; d < 8; ++d) {
    auto& c = count[d];
    if (c[(src[0] >> (8 * d)) & 0xffu] == n) continue;  // every value has this byte
    std::uint32_t sum = 0;
    for (auto& b : c) {
      const std::uint32_t t = b;
      b = sum;
      sum += t;
    }
    for (std::size_t r = 0; r < n; ++r) dst[c[(src[r] >> (8 * d)) & 0xffu]++] = src[r];
    std::swap(src, dst);
  }
  if (src != v.data()) std::copy(src, src + n, v.data());
}

}  // namespace internal

using internal::Headroom;
using internal::Run;

namespace {

int FindRoot(std::vector<int>& parent, int a) {
  while (parent[a] != a) {
    parent[a] = parent[parent[a]];
    a = parent[a];
  }
  return a;
}

void Unite(std::vector<int>& parent, std::vector<int>& size, int a, int b) {
  a = FindRoot(parent, a);
  b = FindRoot(parent, b);
  if (a == b) return;
  if (b < a) std::swap(a, b);
  parent[b] = a;  // the smaller label is the root
  size[a] += size[b];
}

}  // namespace

void MapBuilder::Scratch::Label(WorkspaceMap* map, int mode) {
  const int nx = map->nx, ny = map->ny;
  const std::uint8_t* key = keys[mode].data();
  runs.clear();
  row_begin.resize(ny + 1);
  parent.clear();
  size.clear();
  // Pass 1: runs of equal nonzero key per row; a run joins the previous row's overlapping runs of the same
  // key (4-connectivity, so that regions touching only at a corner, as across a crossing of two curves, stay
  // apart).
  for (int j = 0; j < ny; ++j) {
    row_begin[j] = static_cast<int>(runs.size());
    const std::uint8_t* row = key + static_cast<std::size_t>(j) * nx;
    int i = 0;
    while (i < nx) {
      if (row[i] == 0) {
        ++i;
        continue;
      }
      const int start = i;
      const std::uint8_t kk = row[i];
      while (i < nx && row[i] == kk) ++i;
      const int label = static_cast<int>(parent.size());
      parent.push_back(label);
      size.push_back(i - start);
      runs.push_back({start, i, kk, label});
    }
    if (j > 0) {
      int a = row_begin[j - 1];
      const int a_end = row_begin[j];
      for (int b = row_begin[j]; b < static_cast<int>(runs.size()); ++b) {
        while (a < a_end && runs[a].end <= runs[b].start) ++a;
        for (int c = a; c < a_end && runs[c].start < runs[b].end; ++c) {
          if (runs[c].key == runs[b].key) Unite(parent, size, runs[c].label, runs[b].label);
        }
      }
    }
  }
  row_begin[ny] = static_cast<int>(runs.size());
  // Pass 2: roots to aspect ids in scan order; cells between runs, and components of less than
  // kMinAspectArea (the pieces a thin wedge or sliver falls into near its tip, below the map's resolution),
  // get -1. The threshold is an area, not a cell count, so that it means the same region at every grid size.
  const double min_cells = kMinAspectArea / (map->dx * map->dy);
  label_of_root.assign(parent.size(), -1);
  std::int32_t* aspect = map->modes[mode].aspect.data();
  const double cell_area = map->dx * map->dy;
  for (int j = 0; j < ny; ++j) {
    std::int32_t* row = aspect + static_cast<std::size_t>(j) * nx;
    int filled = 0;
    for (int r = row_begin[j]; r < row_begin[j + 1]; ++r) {
      const Run& run = runs[r];
      const int root = FindRoot(parent, run.label);
      if (size[root] < min_cells) continue;  // below kMinAspectArea: in no aspect
      if (label_of_root[root] < 0) {
        label_of_root[root] = static_cast<int>(map->aspects.size());
        Aspect a;
        a.mode = mode;
        a.assembly_mode = run.key == 2 ? -1 : 1;
        a.seed_cell = j * nx + run.start;
        map->aspects.push_back(a);
      }
      const int id = label_of_root[root];
      Aspect& a = map->aspects[id];
      a.cells += run.end - run.start;
      a.area = a.cells * cell_area;
      std::fill(row + filled, row + run.start, -1);
      std::fill(row + run.start, row + run.end, id);
      filled = run.end;
    }
    std::fill(row + filled, row + nx, -1);
  }
  Headroom(runs);
  Headroom(parent);
  Headroom(size);
  Headroom(label_of_root);
}

}  // namespace kinhaptics::mechanisms
