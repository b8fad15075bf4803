// The workspace map's curves: marching squares over each contoured field ("job") of the models, curve
// points refined near the reach circles, and the segments stitched into curves.
#include <algorithm>
#include <bit>
#include <cstdint>

#include "map_fields.h"
#include "workspace_map_scratch.h"

namespace kinhaptics::mechanisms {

using internal::EndKey;
using internal::EndSegEnd;
using internal::FiveBarModel;
using internal::kRefineCacheBits;
using internal::PackEnd;
using internal::RadixSort;
using internal::RefineEntry;
using internal::Segment;
using internal::SerialModel;

namespace {

// Regula falsi steps for curve points on edges that cross a reach circle (see Contour).
constexpr int kRefineSteps = 6;

// Whether a corner of the 4 x 4 corners around square (i, j) (the square and its 8 neighbours) has the bit.
bool NearReach(const std::uint32_t* bit, int nx, int ny, int i, int j, std::uint32_t mask) {
  for (int jj = std::max(0, j - 1); jj <= std::min(ny - 1, j + 2); ++jj) {
    for (int ii = std::max(0, i - 1); ii <= std::min(nx - 1, i + 2); ++ii) {
      if (bit[jj * nx + ii] & mask) return true;
    }
  }
  return false;
}

}  // namespace

template <class Model>
void MapBuilder::Scratch::Contour(const Model& model, WorkspaceMap* map) {
  const int nx = map->nx, ny = map->ny;
  const std::int64_t h_edges = static_cast<std::int64_t>(nx - 1) * ny;
  const std::uint32_t* bit = bits.data();
  constexpr std::uint32_t kReachBit = 1u << (Model::kJobs - 1);  // the last job is the union's reach
  std::uint32_t active = 0;
  for (int job = 0; job < Model::kJobs; ++job) {
    if (model.JobActive(job)) active |= 1u << job;
  }
  segments.clear();
  const std::int64_t all_edges = h_edges + static_cast<std::int64_t>(nx) * (ny - 1);
  refine_cache.resize(std::size_t{1} << kRefineCacheBits);
  if (++refine_generation == 0) {  // wrapped: stale entries could match again
    std::fill(refine_cache.begin(), refine_cache.end(), RefineEntry{});
    refine_generation = 1;
  }
  const std::uint32_t generation = refine_generation;
  const double x0 = map->box.min_W.x() + 0.5 * map->dx, y0 = map->box.min_W.y() + 0.5 * map->dy;
  typename Model::Sample corner[4], mid;
  for (int j = 0; j + 1 < ny; ++j) {
    for (int i = 0; i + 1 < nx; ++i) {
      const int k = j * nx + i;
      // Corners counter-clockwise: 0 (i, j), 1 (i+1, j), 2 (i+1, j+1), 3 (i, j+1).
      const std::uint32_t b0 = bit[k], b1 = bit[k + 1], b2 = bit[k + nx + 1], b3 = bit[k + nx];
      std::uint32_t diff = (b0 | b1 | b2 | b3) & ~(b0 & b1 & b2 & b3) & active;
      if (diff == 0) continue;
      if ((diff & Model::kIkJobs) != 0 && !NearReach(bit, nx, ny, i, j, kReachBit)) {
        // det A and the limit proxies extend beyond the workspace with zeros of no meaning; a square more
        // than a cell away from every reachable corner cannot hold a kept segment of theirs.
        diff &= ~Model::kIkJobs;
        if (diff == 0) continue;
      }

      const Eigen::Vector2d pc[4] = {{x0 + i * map->dx, y0 + j * map->dy},
                                     {x0 + (i + 1) * map->dx, y0 + j * map->dy},
                                     {x0 + (i + 1) * map->dx, y0 + (j + 1) * map->dy},
                                     {x0 + i * map->dx, y0 + (j + 1) * map->dy}};
      for (int c = 0; c < 4; ++c) model.template Eval<false>(pc[c].x(), pc[c].y(), corner[c]);
      const bool touches_reach = ((b0 | b1 | b2 | b3) & kReachBit) != 0;
      // Edges: 0 bottom (c0 -> c1), 1 right (c1 -> c2), 2 top (c3 -> c2), 3 left (c0 -> c3); oriented so that
      // both squares sharing an edge interpolate the same way and get the same point.
      const std::int64_t edge_id[4] = {
          static_cast<std::int64_t>(j) * (nx - 1) + i, h_edges + static_cast<std::int64_t>(j) * nx + i + 1,
          static_cast<std::int64_t>(j + 1) * (nx - 1) + i, h_edges + static_cast<std::int64_t>(j) * nx + i};
      static constexpr int kEdgeFrom[4] = {0, 1, 3, 0};
      static constexpr int kEdgeTo[4] = {1, 2, 2, 3};
      for (std::uint32_t rest = diff; rest != 0; rest &= rest - 1) {
        const int job = std::countr_zero(rest);
        const double v[4] = {Model::Field(job, corner[0]), Model::Field(job, corner[1]), Model::Field(job, corner[2]),
                             Model::Field(job, corner[3])};
        const int cs = (v[0] >= 0.0) | (v[1] >= 0.0) << 1 | (v[2] >= 0.0) << 2 | (v[3] >= 0.0) << 3;
        const bool refine = Model::Refined(job);
        auto point = [&](int e, bool refined) {
          const int ca = kEdgeFrom[e], cb = kEdgeTo[e];
          double va = v[ca], vb = v[cb];
          double t = va / (va - vb);
          if (refined && (Model::NearKink(corner[ca]) || Model::NearKink(corner[cb]))) {
            // Near a leg's reach circle the angles go like sqrt(distance) (and the extension beyond it is
            // clamped): linear interpolation is off by a good part of a cell. Illinois regula falsi instead.
            const std::int64_t cache_key = job * all_edges + edge_id[e];
            RefineEntry& entry = refine_cache[static_cast<std::size_t>(
                (static_cast<std::uint64_t>(cache_key) * 0x9E3779B97F4A7C15ull) >> (64 - kRefineCacheBits))];
            if (entry.generation == generation && entry.key == cache_key) return entry.p;
            double ta = 0.0, tb = 1.0;
            int side = 0;
            for (int it = 0; it < kRefineSteps; ++it) {
              const Eigen::Vector2d pt = pc[ca] + t * (pc[cb] - pc[ca]);
              model.template Eval<false>(pt.x(), pt.y(), mid);
              const double vt = Model::Field(job, mid);
              if (vt == 0.0) break;
              if ((vt >= 0.0) == (va >= 0.0)) {
                ta = t;
                va = vt;
                if (side == -1) vb *= 0.5;
                side = -1;
              } else {
                tb = t;
                vb = vt;
                if (side == 1) va *= 0.5;
                side = 1;
              }
              t = ta + (tb - ta) * va / (va - vb);
            }
            entry.key = cache_key;
            entry.generation = generation;
            entry.p = pc[ca] + t * (pc[cb] - pc[ca]);
            return entry.p;
          }
          return Eigen::Vector2d(pc[ca] + t * (pc[cb] - pc[ca]));
        };
        auto emit = [&](int ea, int eb) {
          Segment sg{job, {edge_id[ea], edge_id[eb]}, {point(ea, false), point(eb, false)}};
          const Eigen::Vector2d m = 0.5 * (sg.p[0] + sg.p[1]);
          model.template Eval<false>(m.x(), m.y(), mid);
          const bool keep = Model::Keep(job, mid);
          // Refining costs kRefineSteps evaluations per point: only for segments kept, or that may be kept
          // once refined (a corner of the square reaches), not for the extension's curves far outside.
          if (!keep && !(refine && touches_reach)) return;
          if (refine) {
            sg.p[0] = point(ea, true);
            sg.p[1] = point(eb, true);
            if (!keep) {
              const Eigen::Vector2d m2 = 0.5 * (sg.p[0] + sg.p[1]);
              model.template Eval<false>(m2.x(), m2.y(), mid);
              if (!Model::Keep(job, mid)) return;
            }
          }
          segments.push_back(sg);
        };
        const int pop = std::popcount(static_cast<unsigned>(cs));
        if (pop == 1 || pop == 3) {
          const int lone = pop == 1 ? cs : 15 ^ cs;
          const int c = std::countr_zero(static_cast<unsigned>(lone));
          emit((c + 3) & 3, c);
        } else if (cs == 3 || cs == 12) {
          emit(3, 1);
        } else if (cs == 6 || cs == 9) {
          emit(0, 2);
        } else {  // saddle 5 or 10: the centre's sign decides which corners connect
          const bool centre_positive = v[0] + v[1] + v[2] + v[3] >= 0.0;
          if ((cs == 5) == centre_positive) {
            emit(0, 1);
            emit(2, 3);
          } else {
            emit(3, 0);
            emit(1, 2);
          }
        }
      }
    }
  }
  Stitch(map, &Model::Job);
}

template void MapBuilder::Scratch::Contour<SerialModel<false>>(const SerialModel<false>&, WorkspaceMap*);
template void MapBuilder::Scratch::Contour<SerialModel<true>>(const SerialModel<true>&, WorkspaceMap*);
template void MapBuilder::Scratch::Contour<FiveBarModel<false>>(const FiveBarModel<false>&, WorkspaceMap*);
template void MapBuilder::Scratch::Contour<FiveBarModel<true>>(const FiveBarModel<true>&, WorkspaceMap*);

void MapBuilder::Scratch::Stitch(WorkspaceMap* map, internal::JobInfo (*job_info)(int)) {
  const std::int64_t edges =
      static_cast<std::int64_t>(map->nx - 1) * map->ny + static_cast<std::int64_t>(map->nx) * (map->ny - 1);
  const int n = static_cast<int>(segments.size());
  ends.clear();
  for (int s = 0; s < n; ++s) {
    for (int e = 0; e < 2; ++e) ends.push_back(PackEnd(segments[s].job * edges + segments[s].edge[e], 2 * s + e));
  }
  RadixSort(ends, ends_tmp);
  partner.assign(2 * n, -1);
  for (std::size_t r = 0; r + 1 < ends.size(); ++r) {
    if (EndKey(ends[r]) == EndKey(ends[r + 1])) {
      partner[EndSegEnd(ends[r])] = EndSegEnd(ends[r + 1]);
      partner[EndSegEnd(ends[r + 1])] = EndSegEnd(ends[r]);
      ++r;
    }
  }
  visited.assign(n, 0);
  map->curves.clear();
  map->curve_points.clear();
  // Walks from segment s entering at end e; appends the points and marks the segments.
  auto walk = [&](int s, int e, bool closed) {
    Curve c;
    const internal::JobInfo info = job_info(segments[s].job);
    c.kind = info.kind;
    c.mode = info.mode;
    c.joint = info.joint;
    c.closed = closed;
    c.begin = static_cast<int>(map->curve_points.size());
    map->curve_points.push_back(segments[s].p[e]);
    while (s >= 0 && !visited[s]) {
      visited[s] = 1;
      map->curve_points.push_back(segments[s].p[1 - e]);
      const int next = partner[2 * s + (1 - e)];
      if (next < 0) break;
      s = next >> 1;
      e = next & 1;
    }
    if (closed) map->curve_points.pop_back();  // the loop's last point repeats the first
    c.end = static_cast<int>(map->curve_points.size());
    map->curves.push_back(c);
  };
  for (int s = 0; s < n; ++s) {
    if (visited[s]) continue;
    if (partner[2 * s] < 0)
      walk(s, 0, false);
    else if (partner[2 * s + 1] < 0)
      walk(s, 1, false);
  }
  for (int s = 0; s < n; ++s) {
    if (!visited[s]) walk(s, 0, true);
  }
}

}  // namespace kinhaptics::mechanisms
