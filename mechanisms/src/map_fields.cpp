// The workspace map's fields: every cell's reachability, aspect index, joint-limit index and assembly
// mode per mode, sampled from the models of map_fields.h; then the labelling and the contours.
#include <array>
#include <cstdint>
#include <cstdlib>

#include "map_fields.h"
#include "workspace_map_scratch.h"

namespace kinhaptics::mechanisms {

using internal::FiveBarModel;
using internal::Headroom;
using internal::SerialModel;

namespace {

template <class Cells>
void Resize(Cells& v, std::size_t n) {
  v.resize(n);
}

}  // namespace

template <class Model>
void MapBuilder::Scratch::Build(const Model& model, const MapBox& box, int nx, int ny, WorkspaceMap* map) {
  const int cells = nx * ny;
  constexpr int kModes = Model::kModes;
  constexpr bool five_bar = Model::kFiveBar;
  using Sample = typename Model::Sample;
  map->mechanism = five_bar ? MechanismKind::kFiveBar : MechanismKind::kSerial;
  map->box = box;
  map->nx = nx;
  map->ny = ny;
  map->dx = (box.max_W.x() - box.min_W.x()) / nx;
  map->dy = (box.max_W.y() - box.min_W.y()) / ny;
  map->modes.resize(kModes);
  for (auto& m : map->modes) {
    Resize(m.reachable, cells);
    Resize(m.index, cells);
    Resize(m.index_a, five_bar ? cells : 0);
    Resize(m.limit_index, cells);
    Resize(m.assembly, cells);
    Resize(m.aspect, cells);
  }
  Resize(map->reachable_any, cells);
  Resize(map->index_b, five_bar ? cells : 0);
  Resize(bits, cells);
  for (int m = 0; m < kModes; ++m) Resize(keys[m], cells);

  // Raw pointers for the inner loop, in const arrays: byte stores may alias anything, and the compiler must
  // not reload the pointers (or the sample) after each of them.
  auto modes_ptr = [&](auto member) {
    std::array<decltype((map->modes[0].*member).data()), 4> out{};
    for (int m = 0; m < kModes; ++m) out[m] = (map->modes[m].*member).data();
    return out;
  };
  const auto reach = modes_ptr(&ModeFields::reachable);
  const auto index = modes_ptr(&ModeFields::index);
  const auto index_a = modes_ptr(&ModeFields::index_a);
  const auto limit = modes_ptr(&ModeFields::limit_index);
  const auto assembly = modes_ptr(&ModeFields::assembly);
  std::array<std::uint8_t*, 4> key_tmp{};
  for (int m = 0; m < kModes; ++m) key_tmp[m] = keys[m].data();
  const auto key = key_tmp;
  std::uint8_t* const any = map->reachable_any.data();
  float* const index_b = five_bar ? map->index_b.data() : nullptr;
  std::uint32_t* const bit = bits.data();
  const double x0 = box.min_W.x() + 0.5 * map->dx, y0 = box.min_W.y() + 0.5 * map->dy;
  const double dx = map->dx, dy = map->dy;

  Sample s;
  for (int j = 0; j < ny; ++j) {
    const double y = y0 + j * dy;
    for (int i = 0; i < nx; ++i) {
      const int k = j * nx + i;
      model.Eval(x0 + i * dx, y, s);
      const std::uint32_t b = Model::Bits(s);
      bool r[kModes];
      float idx[kModes], lim[kModes], ia[kModes];
      std::int8_t am[kModes];
      std::uint8_t kk[kModes];
#pragma GCC unroll 4
      for (int m = 0; m < kModes; ++m) {
        r[m] = Model::Reachable(s, m);
        if constexpr (five_bar) {
          ia[m] = static_cast<float>(std::abs(s.det[m]));
          const double prod = std::abs(s.det[m]) * s.ib;
          idx[m] = r[m] ? static_cast<float>(prod) : 0.0f;
          ia[m] = r[m] ? ia[m] : 0.0f;
          lim[m] = r[m] ? static_cast<float>(std::max(s.lim1[Model::S1(m)], s.lim2[Model::S2(m)])) : 0.0f;
          const std::int8_t a = s.det[m] >= 0.0 ? 1 : -1;
          am[m] = r[m] ? a : 0;
          kk[m] = static_cast<std::uint8_t>((r[m] && prod > 0.0) ? (a > 0 ? 1 : 2) : 0);
        } else {
          idx[m] = r[m] ? static_cast<float>(s.s) : 0.0f;
          lim[m] = r[m] ? static_cast<float>(s.lim[m]) : 0.0f;
          am[m] = r[m] ? 1 : 0;
          kk[m] = static_cast<std::uint8_t>((r[m] && s.s > 0.0) ? 1 : 0);
        }
      }
      float ib = 0.0f;
      if constexpr (five_bar) ib = static_cast<float>(s.ib);
      bool any_reach = false;
#pragma GCC unroll 4
      for (int m = 0; m < kModes; ++m) {
        any_reach |= r[m];
        index[m][k] = idx[m];
        limit[m][k] = lim[m];
        if constexpr (five_bar) index_a[m][k] = ia[m];
      }
      bit[k] = b;
#pragma GCC unroll 4
      for (int m = 0; m < kModes; ++m) {
        reach[m][k] = r[m];
        assembly[m][k] = am[m];
        key[m][k] = kk[m];
      }
      any[k] = any_reach;
      if constexpr (five_bar) index_b[k] = ib;
    }
  }

  map->aspects.clear();
  for (int m = 0; m < kModes; ++m) Label(map, m);
  Contour(model, map);
  Headroom(segments);
  Headroom(ends);
  Headroom(ends_tmp);
  Headroom(partner);
  Headroom(visited);
  Headroom(runs);
  Headroom(parent);
  Headroom(size);
  Headroom(label_of_root);
  Headroom(map->aspects);
  Headroom(map->curves);
  Headroom(map->curve_points);
}

template void MapBuilder::Scratch::Build<SerialModel<false>>(const SerialModel<false>&, const MapBox&, int, int,
                                                             WorkspaceMap*);
template void MapBuilder::Scratch::Build<SerialModel<true>>(const SerialModel<true>&, const MapBox&, int, int,
                                                            WorkspaceMap*);
template void MapBuilder::Scratch::Build<FiveBarModel<false>>(const FiveBarModel<false>&, const MapBox&, int, int,
                                                              WorkspaceMap*);
template void MapBuilder::Scratch::Build<FiveBarModel<true>>(const FiveBarModel<true>&, const MapBox&, int, int,
                                                             WorkspaceMap*);

}  // namespace kinhaptics::mechanisms
