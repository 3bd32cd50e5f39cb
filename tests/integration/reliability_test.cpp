// SPDX-License-Identifier: GPL-2.0-or-later
// docs/reliability.md is the bad-input table; every row is run here: the fixtures below are made in
// a temporary directory ($TMP in the table), the command is run, and its exit code and message
// (stdout + stderr) must be what the row says.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <regex>
#include <sstream>

#include "geometry/pose.h"
#include "messaging/codec.h"
#include "support/process.h"
#include "support/test_util.h"

namespace {
namespace fs = std::filesystem;

struct Row {
  std::string what, command, message;
  int code = -1;
};

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

// Rows between <!-- cases --> and <!-- /cases -->: | what | `command` | exit | `message` |, "\|" escapes a bar.
std::vector<Row> readTable(const std::string& file) {
  std::ifstream f(file);
  std::string line;
  bool in = false;
  std::vector<Row> rows;
  while (std::getline(f, line)) {
    if (line.find("<!-- cases -->") != std::string::npos) in = true;
    else if (line.find("<!-- /cases -->") != std::string::npos) in = false;
    else if (in && line.rfind("| ", 0) == 0 && line.find('`') != std::string::npos) {
      std::vector<std::string> cells;
      std::string cell;
      for (std::size_t i = 1; i < line.size(); ++i) {
        if (line[i] == '\\' && i + 1 < line.size() && line[i + 1] == '|') {
          cell += '|';
          ++i;
        } else if (line[i] == '|') {
          cells.push_back(trim(cell));
          cell.clear();
        } else {
          cell += line[i];
        }
      }
      if (cells.size() != 4) {
        ADD_FAILURE() << "reliability.md: a row needs 4 cells: " << line;
        continue;
      }
      const auto unquote = [](std::string s) {
        if (s.size() >= 2 && s.front() == '`' && s.back() == '`') s = s.substr(1, s.size() - 2);
        return s;
      };
      rows.push_back({cells[0], unquote(cells[1]), unquote(cells[3]), std::stoi(cells[2])});
    }
  }
  return rows;
}

void writeVispPose(const fs::path& file, const asv::Pose& p, double translation_scale = 1.0) {
  const Eigen::Vector3d tu = p.q.toRotationVector();
  std::ofstream f(file);
  f.precision(12);
  f << "rows: 6\ncols: 1\ndata:\n";
  for (int k = 0; k < 3; ++k) f << "  - [" << p.t[k] * translation_scale << "]\n";
  for (int k = 0; k < 3; ++k) f << "  - [" << tu[k] << "]\n";
}

// Eye-in-hand data consistent with eMc and fMo for the given fPe.
void writeSet(const fs::path& dir, const std::vector<asv::Pose>& fPe) {
  fs::create_directories(dir);
  const asv::Pose eMc{asv::Quaternion::fromAxisAngle(Eigen::Vector3d(0.2, 0.3, 1), 0.7), Eigen::Vector3d(0.05, -0.02, 0.1)};
  const asv::Pose fMo{asv::Quaternion::fromAxisAngle(Eigen::Vector3d(1, 0, 0), M_PI), Eigen::Vector3d(0.5, 0.1, 0.0)};
  for (std::size_t i = 0; i < fPe.size(); ++i) {
    writeVispPose(dir / ("pose_fPe_" + std::to_string(i + 1) + ".yaml"), fPe[i]);
    writeVispPose(dir / ("pose_cPo_" + std::to_string(i + 1) + ".yaml"), (fPe[i] * eMc).inverse() * fMo);
  }
}

asv::Pose pose(const Eigen::Vector3d& axis, double angle, const Eigen::Vector3d& t) {
  return {asv::Quaternion::fromAxisAngle(axis, angle), t};
}

std::vector<asv::Pose> goodMotions() {
  std::vector<asv::Pose> v;
  for (int i = 0; i < 8; ++i) {
    v.push_back(pose(Eigen::Vector3d(std::sin(i), std::cos(1.3 * i), 1.0 + 0.2 * i), 0.3 + 0.1 * i,
                     Eigen::Vector3d(0.4 + 0.02 * i, -0.05 * i, 0.4 + 0.01 * i)));
  }
  return v;
}

void makeFixtures(const fs::path& tmp) {
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const std::vector<asv::Pose> good = goodMotions();
  writeSet(tmp / "good", good);
  for (const char* name : {"empty", "garbled", "nan", "mm"}) writeSet(tmp / name, good);
  std::ofstream(tmp / "empty" / "pose_fPe_3.yaml") << "";
  std::ofstream(tmp / "garbled" / "pose_fPe_3.yaml") << "rows: 6\ncols: [1\ndata: {\n";
  std::ofstream(tmp / "nan" / "pose_cPo_2.yaml") << "rows: 6\ncols: 1\ndata:\n  - [0.1]\n  - [.nan]\n  - [0.3]\n  - [0]\n  - [0]\n  - [0]\n";
  writeVispPose(tmp / "mm" / "pose_fPe_2.yaml", good[1], 1000.0);
  writeSet(tmp / "two", {good[0], good[1]});
  writeSet(tmp / "duplicate", std::vector<asv::Pose>(6, good[0]));
  std::vector<asv::Pose> translations, parallel, flips;
  for (int i = 0; i < 6; ++i) {
    translations.push_back({good[0].q, good[0].t + Eigen::Vector3d(0.03 * i, -0.02 * i, 0.01 * (i % 3))});
    parallel.push_back(pose(Eigen::Vector3d::UnitZ(), 0.2 + 0.25 * i, Eigen::Vector3d(0.4, 0.05 * i, 0.4)));
    flips.push_back(pose(Eigen::Vector3d::UnitX(), (i % 2) * M_PI, Eigen::Vector3d(0.4 + 0.01 * i, 0, 0.4)));
  }
  writeSet(tmp / "translations", translations);
  writeSet(tmp / "parallel", parallel);
  writeSet(tmp / "flips", flips);
  // A rig whose quaternion is not a unit one; a points file with a NaN and one behind the cameras.
  const std::string cams = "camera1: " + asv::test::sourcePath("config/cameras/paper_c1.yaml") + "\ncamera2: " +
                           asv::test::sourcePath("config/cameras/paper_c2.yaml") + "\n";
  std::ofstream(tmp / "rig_nonunit.yaml") << cams << "c2Mc1: {translation_m: [-0.12, 0, 0], quaternion_wxyz: [0.9, 0.1, 0, 0]}\n";
  std::ofstream(tmp / "rig_mm.yaml") << cams << "c2Mc1: {translation_m: [-120, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}\n";
  std::ofstream(tmp / "rig.yaml") << cams << "c2Mc1: {translation_m: [-0.12, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}\n";
  // Lens models and rig files (issue 32).
  const std::string cam = "{fx_px: 500, mu: 1, u0_px: 320, v0_px: 240, width_px: 640, height_px: 480";
  const std::string t = "c2Mc1: {translation_m: [-0.12, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}\n";
  std::ofstream(tmp / "rig_fisheye.yaml") << "camera1: " << cam << ", distortion: {model: fisheye, coefficients: [0.1]}}\ncamera2: " << cam << "}\n" << t;
  std::ofstream(tmp / "rig_nancoef.yaml") << "camera1: " << cam << ", distortion: {model: brown_conrady, coefficients: [-0.3, .nan, 0, 0, 0]}}\ncamera2: " << cam << "}\n" << t;
  std::ofstream(tmp / "rig_rotation.yaml") << "camera1: " << cam << "}\ncamera2: " << cam << "}\n"
                                           << "c2Mc1: {translation_m: [-0.12, 0, 0], rotation_matrix: [[1, 0, 0], [0, 1, 0.2], [0, 0, 1]]}\n";
  std::ofstream(tmp / "rig_nosize.yaml") << "camera1: {fx_px: 500, mu: 1, u0_px: 320, v0_px: 240}\ncamera2: " << cam << "}\n" << t;
  std::ofstream(tmp / "nan.csv") << "u1,v1,u2,v2\n640,512,600,512\n640,nan,600,512\n";
  // Rays that meet behind the cameras: the second camera's pixel lies on the wrong side.
  std::ofstream(tmp / "behind.csv") << "u1,v1,u2,v2\n640,512,700,512\n";
  // Scenarios: joints outside the limits; the tag occluded for the whole run.
  std::ifstream def(asv::test::sourcePath("config/scenario/default.yaml"));
  std::stringstream text;
  text << def.rdbuf();
  std::string scenario = std::regex_replace(text.str(), std::regex("\\.\\./"), asv::test::sourcePath("config/"));
  std::ofstream(tmp / "limits.yaml") << std::regex_replace(scenario, std::regex("initial_joints_deg: \\[-40.1"), "initial_joints_deg: [-400.1");
  std::ofstream(tmp / "blind.yaml") << std::regex_replace(scenario, std::regex("max_steps: 200"), "max_steps: 15\nocclusion_steps: [0, 1000]");
  // Images without any tag.
  fs::create_directories(tmp / "blank");
  for (int i = 1; i <= 2; ++i) {
    std::ofstream img(tmp / "blank" / ("img-" + std::to_string(i) + ".pgm"), std::ios::binary);
    img << "P5\n640 480\n255\n" << std::string(640 * 480, '\x80');
  }
  // An LCM log holding a joint_state_t with a hostile count and a truncated pose_t.
  {
    lcm::LogFile log((tmp / "garbage.lcmlog").string(), "w");
    asv::msg::JointState s;
    s.q = Eigen::VectorXd::Zero(6);
    s.qdot = Eigen::VectorXd::Zero(6);
    asv::joint_state_t m = asv::msg::toMessage(s);
    std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
    m.encode(b.data(), 0, static_cast<int>(b.size()));
    b[24] = 0x7f;  // num_joints = 0x7f000006
    asv::pose_t p;
    p.parent_frame = "c1";
    p.child_frame = "o";
    std::vector<std::uint8_t> pb(static_cast<std::size_t>(p.getEncodedSize()));
    p.encode(pb.data(), 0, static_cast<int>(pb.size()));
    pb.resize(pb.size() / 2);
    for (auto& [channel, bytes] : std::vector<std::pair<std::string, std::vector<std::uint8_t>*>>{{"ASV_JOINT_STATE", &b}, {"ASV_TARGET_POSE", &pb}}) {
      lcm::LogEvent e{};
      e.timestamp = 1;
      e.channel = channel;
      e.datalen = static_cast<int32_t>(bytes->size());
      e.data = bytes->data();
      log.writeEvent(&e);
    }
  }
}

TEST(Reliability, EveryRowOfTheBadInputTableHolds) {
  const fs::path tmp = fs::temp_directory_path() / ("asv_reliability_" + std::to_string(getpid()));
  makeFixtures(tmp);
  const std::vector<Row> rows = readTable(asv::test::sourcePath("docs/reliability.md"));
  ASSERT_GE(rows.size(), 20u);
  for (const Row& row : rows) {
    std::string cmd = row.command, message = row.message;
    const auto subst = [&](const std::string& key, const std::string& value) {
      for (std::string* s : {&cmd, &message}) {
        for (std::size_t at; (at = s->find(key)) != std::string::npos;) s->replace(at, key.size(), value);
      }
    };
    subst("$TMP", tmp.string());
    subst("$SRC", ASV_SOURCE_DIR);
    subst("$DATA", ASV_DATASETS_DIR);
    ASSERT_EQ(cmd.rfind("asv ", 0), 0u) << row.what;
    cmd = std::string(ASV_EXE) + cmd.substr(3);
    const asv::test::CommandResult r = asv::test::runShell("cd " + tmp.string() + " && " + cmd + " 2>&1");
    EXPECT_EQ(r.code, row.code) << row.what << "\n$ " << cmd << "\n" << r.out;
    EXPECT_NE(r.out.find(message), std::string::npos) << row.what << ": expected '" << message << "' in\n" << r.out;
  }
  fs::remove_all(tmp);
}

}  // namespace
