// A parameter's fault in plain words (param_fault.h).
#include "kinhaptics/mechanisms/param_fault.h"

namespace kinhaptics::mechanisms {
namespace {

const char* Words(ParamId id) {
  switch (id) {
    case ParamId::kBehaviour:
      return "behaviour";
    case ParamId::kRendering:
      return "rendering";
    case ParamId::kDt:
      return "time step";
    case ParamId::kFrictionStiffness:
      return "friction anchor stiffness";
    case ParamId::kCouplerStiffness:
      return "coupler stiffness";
    case ParamId::kCouplerDamping:
      return "coupler damping";
    case ParamId::kFrictionC:
      return "friction c";
    case ParamId::kFrictionF1:
      return "friction f1";
    case ParamId::kFrictionF2:
      return "friction f2";
    case ParamId::kLength:
      return "link length";
    case ParamId::kJointLimit:
      return "joint limit";
    case ParamId::kLimitMargin:
      return "joint-limit margin";
    case ParamId::kMass:
      return "link mass";
    case ParamId::kJointDamping:
      return "joint damping";
    case ParamId::kJointFriction:
      return "joint friction";
    case ParamId::kObstacle:
      return "obstacle";
  }
  return "parameter";
}

}  // namespace

std::string ToString(const ParamFault& fault) {
  // Appends only: GCC 12 at -O3 warns (-Wrestrict, a known false positive) on " " + std::to_string(...).
  std::string s = Words(fault.id);
  if (fault.index >= 0) {
    s += ' ';
    s += std::to_string(fault.index);
  }
  s += ' ';
  s += fault.what;
  return s;
}

}  // namespace kinhaptics::mechanisms
