// SPDX-License-Identifier: GPL-2.0-or-later
// Angle units: asv computes in radians and converts to degrees only at the edges.
#pragma once

#include <cmath>

namespace asv {

constexpr double kRadPerDeg = M_PI / 180.0;
constexpr double kDegPerRad = 180.0 / M_PI;

}  // namespace asv
