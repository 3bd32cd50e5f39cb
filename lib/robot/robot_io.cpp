// SPDX-License-Identifier: GPL-2.0-or-later
#include "robot/robot_io.h"

#include "geometry/error.h"
#include "io/yaml_fields.h"
#include "geometry/units.h"

namespace asv {

ScrewChain loadRobot(const std::string& file) {
  const io::Field root = io::Field::load(file);
  const io::Field joints = root["joints"];
  if (joints.size() == 0) joints.fail("a non-empty list of joints");
  // Lengths in a robot file are metres; anything above 100 m is almost surely millimetres.
  constexpr double kMaxLength = 100.0;
  std::vector<ScrewJoint> chain;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const io::Field j = joints[i];
    ScrewJoint sj;
    sj.name = j.has("name") ? j["name"].text() : "j" + std::to_string(i + 1);
    sj.axis = j["axis"].vector3();
    if (sj.axis.norm() < 1e-12) j["axis"].fail("a nonzero axis vector");
    sj.point = j["point_m"].vector3();
    if (sj.point.cwiseAbs().maxCoeff() > kMaxLength) j["point_m"].fail("metres (a value above 100 m looks like millimetres)");
    sj.limits.position_min = j["position_min_deg"].number(-3600, 3600) * kRadPerDeg;
    sj.limits.position_max = j["position_max_deg"].number(-3600, 3600) * kRadPerDeg;
    if (sj.limits.position_min >= sj.limits.position_max) j["position_max_deg"].fail("a value above position_min_deg");
    sj.limits.velocity_max = j["velocity_max_deg_s"].number(1e-6, 1e5) * kRadPerDeg;
    chain.push_back(sj);
  }
  const Pose M = root["tool"].pose();
  if (M.t.cwiseAbs().maxCoeff() > kMaxLength) root["tool"].fail("a translation in metres (above 100 m looks like millimetres)");
  return ScrewChain(std::move(chain), M, root.has("name") ? root["name"].text() : file);
}

}  // namespace asv
