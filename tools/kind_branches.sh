#!/bin/sh
# The lines above mechanisms/ that branch on the mechanism kind (serial arm or five-bar): a test of the kind
# (IsSerial, AsSerial, AsFiveBar, a comparison with MechanismKind::k... or a per-linkage ParamScope, or with
# the GUI's kSerial / kFiveBar side indices), a look into the Linkage variant (holds_alternative, get_if,
# visit), a switch case on the kind, and a condition or ternary on a bool named serial / five_bar.
# The kind is decided in mechanisms/ (linkage.h); above it only where two linkages are drawn or built
# differently. Usage: tools/kind_branches.sh [REVISION] | wc -l   (run at the repository's root)
exec git grep -nE '\b(IsSerial|AsSerial|AsFiveBar)\(|holds_alternative<|get_if<[a-z:]*(SerialArm|FiveBar)>|std::visit\(|case [a-z:]*MechanismKind::k|MechanismKind::k(Serial|FiveBar) *([=!]=|\?)|[=!]= *[a-z:]*MechanismKind::k|ParamScope::k(Serial|FiveBar) *([=!]=|\?)|[=!]= *[a-z:]*ParamScope::k(Serial|FiveBar)|[=!]= *k(Serial|FiveBar)\b|\bk(Serial|FiveBar) *([=!]=|\?)|\b(serial|five_bar|is_serial|fivebar)\b *(\?|&&|\|\|)|(if|while) \(!?(serial|five_bar|is_serial)\b|!(serial|five_bar|is_serial)\b' "$@" -- \
  'gui/*.cpp' 'gui/*.h' 'engine/*.cpp' 'engine/*.h' 'haptics/*.cpp' 'haptics/*.h' 'scenes/*.cpp' 'scenes/*.h' \
  'figures/*.cpp' 'figures/*.h' 'evaluation/*.cpp' 'evaluation/*.h' 'text/*.cpp' 'text/*.h' 'cli/*.cpp' 'cli/*.h'
