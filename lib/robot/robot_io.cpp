// SPDX-License-Identifier: GPL-2.0-or-later
#include "robot/robot_io.h"

#include "geometry/error.h"
#include "io/yaml_fields.h"
#include "geometry/units.h"

namespace asv {

namespace {
/// One joint of a robot file: its screw axis, its limits and its velocity loop.
ScrewJoint loadJoint(const io::Field& j, std::size_t i) {
  // Lengths in a robot file are metres; anything above 100 m is almost surely millimetres.
  constexpr double kMaxLength = 100.0;
  j.allowOnly({"name", "axis", "point_m", "position_min_deg", "position_max_deg", "velocity_max_deg_s", "acceleration_max_deg_s2",
               "jerk_max_deg_s3", "velocity_time_constant_s", "velocity_bandwidth_hz", "velocity_damping"});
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
  // Absent: no limit (the ideal arm of a file without them).
  if (j.has("acceleration_max_deg_s2")) sj.limits.acceleration_max = j["acceleration_max_deg_s2"].number(1e-3, 1e7) * kRadPerDeg;
  if (j.has("jerk_max_deg_s3")) sj.limits.jerk_max = j["jerk_max_deg_s3"].number(1e-3, 1e9) * kRadPerDeg;
  if (j.has("velocity_time_constant_s")) sj.loop.time_constant_s = j["velocity_time_constant_s"].number(2e-3, 1.0);
  if (j.has("velocity_bandwidth_hz")) {
    if (j.has("velocity_time_constant_s")) j["velocity_bandwidth_hz"].fail("either velocity_time_constant_s (first order) or velocity_bandwidth_hz (second order), not both");
    sj.loop.bandwidth_hz = j["velocity_bandwidth_hz"].number(0.1, 100.0);
    sj.loop.damping = j.has("velocity_damping") ? j["velocity_damping"].number(0.05, 5.0) : 0.7;
  } else if (j.has("velocity_damping")) {
    j["velocity_damping"].fail("velocity_bandwidth_hz beside it (the damping of a second-order velocity loop)");
  }
  return sj;
}

ArmPlantSettings loadPlant(const io::Field& root) {
  ArmPlantSettings p;
  if (root.has("command_latency_s")) p.command_latency_s = root["command_latency_s"].number(0.0, 1.0);
  if (root.has("encoder_resolution_deg")) p.encoder_resolution_rad = root["encoder_resolution_deg"].number(0.0, 5.0) * kRadPerDeg;
  if (root.has("limits")) {
    const std::string policy = root["limits"].text();
    if (policy == "abort") {
      p.limits = LimitPolicy::Abort;
    } else if (policy != "clamp") {
      root["limits"].fail("clamp or abort");
    }
  }
  return p;
}
}  // namespace

ScrewChain loadRobot(const std::string& file) {
  const io::Field root = io::Field::load(file);
  root.allowOnly({"name", "joints", "tool", "command_latency_s", "encoder_resolution_deg", "limits"});
  const io::Field joints = root["joints"];
  if (joints.size() == 0) joints.fail("a non-empty list of joints");
  std::vector<ScrewJoint> chain;
  for (std::size_t i = 0; i < joints.size(); ++i) chain.push_back(loadJoint(joints[i], i));
  const Pose M = root["tool"].pose();
  if (M.t.cwiseAbs().maxCoeff() > 100.0) root["tool"].fail("a translation in metres (above 100 m looks like millimetres)");
  ScrewChain robot(std::move(chain), M, root.has("name") ? root["name"].text() : file);
  robot.setPlant(loadPlant(root));
  return robot;
}

}  // namespace asv
