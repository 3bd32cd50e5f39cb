// SPDX-License-Identifier: GPL-2.0-or-later
// asv fk: forward kinematics of a screw-chain robot.
#include <iomanip>
#include <iostream>

#include "common.h"
#include "geometry/error.h"
#include "robot/robot_io.h"
#include "geometry/units.h"

namespace asv::app {

void addFk(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  state->app = root.add_subcommand("fk", "Forward kinematics: print rMe for the given joint angles");
  auto robot_file = std::make_shared<std::string>(defaultConfig("robots/staubli_6r.yaml"));
  auto joints = std::make_shared<std::string>();
  state->app->add_option("--robot", *robot_file, "Robot description YAML")->capture_default_str();
  state->app->add_option("--joints-deg", *joints, "Joint angles in degrees, comma-separated (q1,...,qn)")->required();
  state->app->add_flag("--json", state->json, "Print one JSON object: {\"rMe\": <pose>}");
  state->run = [state, robot_file, joints]() {
    const ScrewChain robot = loadRobot(*robot_file);
    const std::vector<double> q_deg = parseList(*joints, "--joints-deg");
    if (q_deg.size() != robot.dof()) {
      throw InputError("--joints-deg: robot '" + robot.name() + "' has " + std::to_string(robot.dof()) + " joints, got " +
                       std::to_string(q_deg.size()) + " values");
    }
    Eigen::VectorXd q(static_cast<Eigen::Index>(q_deg.size()));
    for (std::size_t i = 0; i < q_deg.size(); ++i) q[static_cast<Eigen::Index>(i)] = q_deg[i] * kRadPerDeg;
    const Pose rMe = robot.forwardKinematics(q);
    const std::vector<std::size_t> outside = robot.positionLimitViolations(q);
    if (state->json) {
      nlohmann::json j{{"rMe", json::pose(rMe)}};
      nlohmann::json lim = nlohmann::json::array();
      for (std::size_t i : outside) lim.push_back(robot.joints()[i].name);
      j["joints_outside_limits"] = lim;
      printJson(j);
      return 0;
    }
    const Eigen::Vector3d tu = rMe.q.canonical().toRotationVector();
    const Quaternion qc = rMe.q.canonical();
    std::cout << std::fixed << std::setprecision(6) << "rMe translation_mm: " << (rMe.t * 1e3).transpose() << "\n"
              << "rMe quaternion_wxyz: " << qc.w << " " << qc.x << " " << qc.y << " " << qc.z << "\n"
              << "rMe theta_u_deg: " << (tu * kDegPerRad).transpose() << "\n"
              << "rMe matrix:\n" << rMe.matrix() << "\n";
    for (std::size_t i : outside) std::cerr << "asv: warning: joint " << robot.joints()[i].name << " is outside its limits\n";
    return 0;
  };
  out.push_back(std::move(cmd));
}

}  // namespace asv::app
