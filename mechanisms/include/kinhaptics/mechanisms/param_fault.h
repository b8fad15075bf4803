#pragma once
/// What a check of a simulation's parameters refused: which parameter, by what it is (not by a name), and
/// why. The checks of every layer (the linkages here, engine::Validate above) say their faults this way; the
/// parameter table (scenes/params.h) holds the one row of each parameter, spells its scene key, and says a
/// fault as "KEY WHAT". The ids of the parameters the engine adds (the step, the coupler) are here too, so
/// that one type carries a fault up from any layer.

#include <string>

namespace kinhaptics::mechanisms {

enum class ParamId {
  kBehaviour,
  kRendering,
  kDt,
  kFrictionStiffness,  ///< the friction proxy's anchor spring
  kCouplerStiffness,
  kCouplerDamping,
  kFrictionC,
  kFrictionF1,
  kFrictionF2,
  kLength,      ///< index: the link in the linkage's order (serial l1, l2; five-bar l0 ... l4); -1 all
  kJointLimit,  ///< index: the actuated joint (0, 1)
  kLimitMargin,
  kMass,  ///< index: the link
  kJointDamping,
  kJointFriction,
  kObstacle,  ///< index: the disc; -1 the count
};

struct ParamFault {
  ParamId id = ParamId::kBehaviour;
  int index = -1;    ///< which one of a list (see ParamId); -1 none or all
  std::string what;  ///< the rest of the sentence after the key: "must be > 0 and finite [N/m], got -1"
};

/// The fault in plain words, without the scene's keys ("link length 1 must be > 0 ..."), for an exception a
/// program raises on parameters it should have checked.
std::string ToString(const ParamFault& fault);

}  // namespace kinhaptics::mechanisms
