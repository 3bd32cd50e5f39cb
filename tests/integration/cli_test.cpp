// SPDX-License-Identifier: GPL-2.0-or-later
// The `asv` command as a user runs it: JSON layout, exit codes 0/2/3, --help on every subcommand.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <visp3/core/vpImageConvert.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include <visp3/io/vpImageIo.h>

#include "calibration/dataset_io.h"
#include "camera/camera_io.h"
#include "geometry/pose.h"
#include "paper/reference_setup.h"
#include "vision/renderer.h"
#include "vision/target.h"
#include "stereo/general_solution.h"
#include "stereo/rig_io.h"
#include "support/process.h"
#include "support/test_util.h"

namespace {
using asv::test::CommandResult;

CommandResult run(const std::string& args) { return asv::test::runShell(std::string(ASV_EXE) + " " + args + " 2>/dev/null"); }

nlohmann::json json(const CommandResult& r) {
  try {
    return nlohmann::json::parse(r.out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "stdout is not one JSON object: " << e.what() << "\n" << r.out;
    return {};
  }
}

std::string temp(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  std::ofstream(path) << text;
  return path;
}

void expectPoseLayout(const nlohmann::json& pose) {
  ASSERT_TRUE(pose.contains("translation_m"));
  ASSERT_EQ(pose["translation_m"].size(), 3u);
  ASSERT_EQ(pose["quaternion_wxyz"].size(), 4u);
  ASSERT_EQ(pose["theta_u_rad"].size(), 3u);
  EXPECT_GE(pose["quaternion_wxyz"][0].get<double>(), 0.0);
}
}  // namespace

TEST(Cli, HelpOnEverySubcommand) {
  for (const char* sub : {"", "fk", "reconstruct", "paper", "paper reconstruct", "paper sensitivity", "handeye", "compare", "poses", "sim",
                          "node", "launch", "echo"}) {
    const CommandResult r = run(std::string(sub) + " --help");
    EXPECT_EQ(r.code, 0) << sub;
    EXPECT_NE(r.out.find("--"), std::string::npos) << sub;
  }
}

/// The subcommand names a --help lists under "Subcommands:".
std::vector<std::string> subcommandsOf(const std::string& help) {
  std::vector<std::string> out;
  std::istringstream in(help.substr(std::min(help.size(), help.find("Subcommands:"))));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    if (line.size() > 2 && line.rfind("  ", 0) == 0 && std::islower(static_cast<unsigned char>(line[2]))) {
      out.push_back(line.substr(2, line.find(' ', 2) - 2));
    }
  }
  return out;
}

TEST(Cli, ReferenceMatchesHelp) {
  // docs/cli.md holds every subcommand's --help verbatim (scripts/gen-cli-docs.sh writes it); the
  // subcommands are the ones `asv --help` lists (and theirs), so a new one cannot be missed.
  std::ifstream f(asv::test::sourcePath("docs/cli.md"));
  std::stringstream doc;
  doc << f.rdbuf();
  std::vector<std::string> all = {""};
  for (const std::string& s1 : subcommandsOf(run("--help").out)) {
    const std::vector<std::string> nested = subcommandsOf(run(s1 + " --help").out);
    if (nested.empty()) all.push_back(s1);
    for (const std::string& s2 : nested) all.push_back(s1 + " " + s2);
  }
  EXPECT_GE(all.size(), 13u) << "asv --help lists fewer subcommands than expected";
  for (const std::string& sub : all) {
    const CommandResult r = run(sub + " --help");
    ASSERT_EQ(r.code, 0) << sub;
    std::string help = r.out;
    for (std::size_t at; (at = help.find(ASV_SOURCE_DIR)) != std::string::npos;) help.replace(at, std::string(ASV_SOURCE_DIR).size(), "<source>");
    EXPECT_NE(doc.str().find("## asv" + (sub.empty() ? "" : " " + sub) + "\n\n```text\n" + help + "```"), std::string::npos)
        << "docs/cli.md is out of date for 'asv " << sub << "': run scripts/gen-cli-docs.sh";
  }
}

TEST(Docs, MessageReferenceNamesEveryLcmTypeAndField) {
  // docs/messages.md's table names every type of lcm_types/ and each of its fields (utime and seq
  // are described once for all).
  std::ifstream f(asv::test::sourcePath("docs/messages.md"));
  std::stringstream doc;
  doc << f.rdbuf();
  int types = 0;
  for (const auto& e : std::filesystem::directory_iterator(asv::test::sourcePath("lcm_types"))) {
    if (e.path().extension() != ".lcm") continue;
    std::ifstream t(e.path());
    std::stringstream text;
    text << t.rdbuf();
    std::smatch m;
    const std::string body = text.str();
    ASSERT_TRUE(std::regex_search(body, m, std::regex("struct\\s+(\\w+)"))) << e.path();
    const std::string type = m[1];
    ++types;
    EXPECT_NE(doc.str().find("`" + type + "`"), std::string::npos) << "docs/messages.md does not name " << type;
    const std::regex field(R"(\n\s*[\w.]+\s+(\w+)\s*(\[[^\]]*\])?\s*;)");
    for (auto it = std::sregex_iterator(body.begin(), body.end(), field); it != std::sregex_iterator(); ++it) {
      const std::string name = (*it)[1];
      if (name == "utime" || name == "seq") continue;
      const bool named = doc.str().find("`" + name + "`") != std::string::npos || doc.str().find("`" + name + "[") != std::string::npos;
      EXPECT_TRUE(named) << "docs/messages.md: " << type << "." << name << " is not described";
    }
  }
  EXPECT_EQ(types, 8);
}

TEST(Cli, FkJson) {
  const CommandResult r = run("fk --joints-deg 0,90,0,0,0,0 --json");
  ASSERT_EQ(r.code, 0);
  const nlohmann::json j = json(r);
  expectPoseLayout(j["rMe"]);
  EXPECT_NEAR(j["rMe"]["translation_m"][1].get<double>(), -0.625, 1e-12);
  EXPECT_NEAR(j["rMe"]["translation_m"][2].get<double>(), 0.625, 1e-12);
}

TEST(Cli, BadInputExitsTwoWithJsonError) {
  for (const std::string& args : {std::string("fk --joints-deg 0,0,0,0,0 --json"), std::string("fk --joints-deg 0,x,0,0,0,0 --json"),
                                  std::string("fk --robot /nonexistent.yaml --joints-deg 0,0,0,0,0,0 --json"),
                                  std::string("fk --json"), std::string("paper reconstruct --config /nonexistent.yaml --json"),
                                  std::string("paper sensitivity --trials -1 --json")}) {
    const CommandResult r = run(args);
    EXPECT_EQ(r.code, 2) << args;
    const nlohmann::json j = json(r);
    EXPECT_EQ(j.value("kind", ""), "input") << args;
    EXPECT_FALSE(j.value("error", "").empty()) << args;
  }
}

TEST(Cli, PaperReconstructTruth) {
  const CommandResult r = run("paper reconstruct --truth --json --config " + asv::test::sourcePath("config/paper/reference.yaml"));
  ASSERT_EQ(r.code, 0);
  const nlohmann::json j = json(r);
  EXPECT_EQ(j["points"].get<int>(), 325);
  EXPECT_LE(j["max_error_mm"].get<double>(), 1e-9);
  EXPECT_LE(j["max_abs_error_mm"]["z"].get<double>(), j["max_error_mm"].get<double>());
}

TEST(Cli, ReconstructMatchesLibraryAndFlagsDegenerateRig) {
  const asv::paper::ReferenceSetup s = asv::paper::loadReferenceSetup(asv::test::sourcePath("config/paper/reference.yaml"));
  const asv::paper::ReconstructionReport truth = asv::paper::reconstructHemisphere(s, s.rig(), s.eMc1, {});
  const std::string rig = temp("asv_cli_rig.yaml",
                               "camera1: " + asv::test::sourcePath("config/cameras/paper_c1.yaml") + "\ncamera2: " +
                                   asv::test::sourcePath("config/cameras/paper_c2.yaml") + "\n");
  {
    std::ofstream f(rig, std::ios::app);
    const asv::Pose c2Mc1 = s.c2Mc1();
    f.precision(17);
    f << "c2Mc1: {translation_m: [" << c2Mc1.t.x() << ", " << c2Mc1.t.y() << ", " << c2Mc1.t.z() << "], quaternion_wxyz: ["
      << c2Mc1.q.w << ", " << c2Mc1.q.x << ", " << c2Mc1.q.y << ", " << c2Mc1.q.z << "]}\n";
  }
  std::ostringstream csv;
  csv.precision(17);
  csv << "u1,v1,u2,v2\n";
  for (std::size_t i = 0; i < 10; ++i) {
    const auto& p = truth.points[i * 30];
    csv << p.uv1.x() << "," << p.uv1.y() << "," << p.uv2.x() << "," << p.uv2.y() << "\n";
  }
  const std::string points = temp("asv_cli_points.csv", csv.str());
  const CommandResult r = run("reconstruct --rig " + rig + " --points " + points + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = json(r);
  ASSERT_EQ(j["points"].size(), 10u);
  for (std::size_t i = 0; i < 10; ++i) {
    const auto& p = truth.points[i * 30];
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(j["points"][i]["P_c1_m"][k].get<double>(), p.stereo.P_c1[k], 1e-12);
  }
  // Zero baseline: well-formed, unsolvable -> exit 3.
  const std::string zero = temp("asv_cli_zero_rig.yaml",
                                "camera1: {fx_px: 800, mu: 1, u0_px: 0, v0_px: 0, width_px: 640, height_px: 480}\n"
                                "camera2: {fx_px: 800, mu: 1, u0_px: 0, v0_px: 0, width_px: 640, height_px: 480}\n"
                                "c2Mc1: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}\n");
  const CommandResult d = run("reconstruct --rig " + zero + " --points " + points + " --json");
  EXPECT_EQ(d.code, 3);
  EXPECT_EQ(json(d).value("kind", ""), "degenerate");
  // A malformed CSV line names the file and line.
  const CommandResult bad = run("reconstruct --rig " + rig + " --points " + temp("asv_cli_bad.csv", "1,2,3,4\n1,2,nan,4\n") + " --json");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(json(bad).value("error", "").find("asv_cli_bad.csv:2"), std::string::npos);
}

TEST(Cli, HandEyeOnThePandaRecording) {
  const std::string d = asv::test::datasetPath("visp-3.5-panda-poses/");
  const std::string out = (std::filesystem::temp_directory_path() / "asv_cli_eMc.yaml").string();
  std::filesystem::remove(out);
  const CommandResult r = run("handeye --rMe '" + d + "pose_fPe_%d.yaml' --cMo '" + d + "pose_cPo_%d.yaml' --json --output " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = json(r);
  expectPoseLayout(j["eMc"]);
  expectPoseLayout(j["rMo"]);
  EXPECT_EQ(j["pairs_used"].get<int>(), 28);
  EXPECT_EQ(j["pairs_rejected"].get<int>(), 0);
  EXPECT_LT(j["residual"]["translation_mm"].get<double>(), 2.762);  // ViSP's own: 2.762 mm
  // ViSP's printed eMc, to the data's precision.
  EXPECT_NEAR(j["eMc"]["translation_m"][0].get<double>(), 0.05346, 1e-3);
  EXPECT_NEAR(j["eMc"]["theta_u_rad"][2].get<double>(), 1.5746, 5e-3);
  ASSERT_TRUE(std::filesystem::exists(out));
  // Eye-to-hand names its outputs rMc / eMo.
  const CommandResult e = run("handeye --eye-to-hand --method robust --rMe '" + d + "pose_fPe_%d.yaml' --cMo '" + d + "pose_cPo_%d.yaml' --json");
  ASSERT_EQ(e.code, 0);
  EXPECT_TRUE(json(e).contains("rMc"));
  EXPECT_TRUE(json(e).contains("eMo"));
  // Missing files and degenerate motions.
  const CommandResult m = run("handeye --rMe '/nonexistent/pose_fPe_%d.yaml' --cMo '" + d + "pose_cPo_%d.yaml' --json");
  EXPECT_EQ(m.code, 2);
  EXPECT_EQ(json(m).value("kind", ""), "input");
}

TEST(Cli, HandEyeCrossValidationFlagsAViewCorruptedInEachRealRecording) {
  // The three real recordings: clean, no view is flagged; with one camera pose turned by 3 deg and
  // moved by 20 mm (a bad detection), --drop-outliers names it, re-solves without it and the
  // result's ViSP residual falls.
  const auto base = std::filesystem::temp_directory_path() / "asv_cli_cv";
  std::filesystem::remove_all(base);
  const std::string panda = asv::test::datasetPath("visp-3.5-panda-poses/"), eih = asv::test::datasetPath("visp-3.7-franka-eye-in-hand/"),
                    eth = asv::test::datasetPath("visp-3.7-franka-eye-to-hand/");
  ASSERT_EQ(run("poses --images '" + eih + "franka_image-%d.png' --camera " + eih + "franka_camera.xml --target chessboard:9x6:0.0236 --output-dir " +
                (base / "eih").string() + " --json")
                .code,
            0);
  ASSERT_EQ(run("poses --images '" + eth + "franka_image-%d.png' --camera " + eth + "franka_camera_visp.xml --target apriltag:36h11:0.048 --output-dir " +
                (base / "eth").string() + " --json")
                .code,
            0);
  std::filesystem::create_directories(base / "panda");
  for (int i = 1; i <= 8; ++i) {
    std::filesystem::copy_file(panda + "pose_cPo_" + std::to_string(i) + ".yaml", base / "panda" / ("pose_cPo_" + std::to_string(i) + ".yaml"));
  }
  struct Recording {
    std::string name, rMe, flags;
    int bad;
  };
  for (const Recording& rec : {Recording{"panda", panda + "pose_fPe_%d.yaml", "", 3}, Recording{"eih", eih + "franka_pose_rPe_%d.yaml", "", 6},
                               Recording{"eth", eth + "franka_pose_rPe_%d.yaml", " --eye-to-hand", 2}}) {
    const std::string cMo = (base / rec.name / "pose_cPo_%d.yaml").string();
    const std::string args = "handeye" + rec.flags + " --rMe '" + rec.rMe + "' --cMo '" + cMo + "' --json";
    const CommandResult clean = run(args + " --cross-validate");
    ASSERT_EQ(clean.code, 0) << rec.name << clean.out;
    const nlohmann::json c = json(clean);
    EXPECT_EQ(c["cross_validation"]["rows"].size(), 12u) << rec.name;
    EXPECT_TRUE(c["cross_validation"]["outliers"].empty()) << rec.name;
    EXPECT_EQ(c["cross_validation"]["asv_noise_model"], "lever-arm") << rec.name;
    EXPECT_EQ(c["noise_model"]["used"], "lever-arm") << rec.name;
    const std::string file = (base / rec.name / ("pose_cPo_" + std::to_string(rec.bad) + ".yaml")).string();
    const asv::Pose p = asv::readVispPoseYaml(file);
    asv::writeVispPoseYaml(file, asv::Pose(asv::Quaternion::fromAxisAngle(Eigen::Vector3d(1, 2, -1).normalized(), 3.0 * M_PI / 180),
                                           Eigen::Vector3d(0.0115, -0.0115, 0.0115)) * p);
    const CommandResult with = run(args);
    const CommandResult dropped = run(args + " --drop-outliers");
    ASSERT_EQ(dropped.code, 0) << rec.name << dropped.out;
    const nlohmann::json d = json(dropped);
    EXPECT_EQ(d["dropped_views"], nlohmann::json::array({rec.bad})) << rec.name << " " << d["cross_validation"]["outlier_score"];
    EXPECT_EQ(d["cross_validation"]["outliers"], nlohmann::json::array({rec.bad})) << rec.name;
    EXPECT_EQ(d["indices"].size(), 7u);
    EXPECT_TRUE(d.contains("cross_validation_after_drop"));
    for (const char* part : {"rotation_deg", "translation_mm"}) {
      EXPECT_LT(d["residual"][part].get<double>(), json(with)["residual"][part].get<double>()) << rec.name << " " << part;
    }
    // asv compare compares the methods without it.
    const CommandResult cmp = run("compare" + rec.flags + " --rMe '" + rec.rMe + "' --cMo '" + cMo + "' --repeat 1 --drop-outliers --json");
    ASSERT_EQ(cmp.code, 0) << cmp.out;
    EXPECT_EQ(json(cmp)["dropped_views"], nlohmann::json::array({rec.bad})) << rec.name;
    EXPECT_EQ(json(cmp)["methods"].size(), 11u);
    // The text output names the view too.
    const CommandResult text = run("handeye" + rec.flags + " --rMe '" + rec.rMe + "' --cMo '" + cMo + "'");
    EXPECT_NE(text.out.find("Probable outlier: " + std::to_string(rec.bad)), std::string::npos) << text.out;
  }
}

TEST(Cli, HandEyeDegenerateMotionsExitThree) {
  // Three views rotating about one axis only.
  const auto dir = std::filesystem::temp_directory_path() / "asv_cli_parallel";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (int i = 1; i <= 4; ++i) {
    const double a = 0.3 * i;
    std::ofstream(dir / ("pose_fPe_" + std::to_string(i) + ".yaml"))
        << "rows: 6\ncols: 1\ndata:\n  - [0.5]\n  - [" << 0.01 * i << "]\n  - [0.3]\n  - [0]\n  - [0]\n  - [" << a << "]\n";
    std::ofstream(dir / ("pose_cPo_" + std::to_string(i) + ".yaml"))
        << "rows: 6\ncols: 1\ndata:\n  - [0.1]\n  - [0]\n  - [0.5]\n  - [0]\n  - [0]\n  - [" << -a << "]\n";
  }
  const CommandResult r = run("handeye --rMe '" + (dir / "pose_fPe_%d.yaml").string() + "' --cMo '" +
                              (dir / "pose_cPo_%d.yaml").string() + "' --json");
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_EQ(json(r).value("kind", ""), "degenerate");
  EXPECT_NE(json(r).value("error", "").find("parallel"), std::string::npos);
}

TEST(Cli, CompareSyntheticHasEveryMethodAndTruth) {
  const CommandResult r = run("compare --synthetic 8 --noise-deg 0.1 --noise-mm 0.2 --seed 3 --repeat 1 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = json(r);
  ASSERT_EQ(j["methods"].size(), 11u);
  for (const auto& m : j["methods"]) {
    if (!m["ok"].get<bool>()) continue;
    EXPECT_TRUE(m.contains("error")) << m["method"];
    EXPECT_GE(m["time_us"].get<double>(), 0.0);
  }
  EXPECT_EQ(j["methods"][2]["method"], "asv refined");
  EXPECT_LT(j["methods"][2]["error"]["rotation_deg"].get<double>(), 1.0);
}

TEST(Cli, PaperReconstructCalibratedAndSensitivity) {
  const std::string cfg = " --config " + asv::test::sourcePath("config/paper/reference.yaml");
  const CommandResult r = run("paper reconstruct --json" + cfg);
  ASSERT_EQ(r.code, 0);
  const nlohmann::json j = json(r);
  EXPECT_EQ(j["rig"], "calibrated");
  EXPECT_LE(j["max_error_mm"].get<double>(), 1e-9);
  EXPECT_TRUE(j["parameter_errors"].contains("eMc1"));
  const std::string out = (std::filesystem::temp_directory_path() / "asv_cli_sensitivity").string();
  std::filesystem::remove_all(out);
  const CommandResult s = run("paper sensitivity --trials 2 --json --out " + out + cfg);
  ASSERT_EQ(s.code, 0);
  const nlohmann::json k = json(s);
  EXPECT_EQ(k["sweeps"]["hand_eye_rotation"].size(), 11u);
  EXPECT_EQ(k["sweeps"]["focal_length"].size(), 9u);
  EXPECT_EQ(k["sweeps"]["inter_camera_rotation"].size(), 11u);
  for (const char* key : {"max_mm", "rms_mm", "median_mm"}) EXPECT_TRUE(k["sweeps"]["focal_length"][0]["robust"].contains(key));
  EXPECT_TRUE(std::filesystem::exists(out + "/index.md"));
  EXPECT_TRUE(std::filesystem::exists(out + "/sweep_inter_camera_rotation.csv"));
}

TEST(Cli, PosesThenHandEyeOnTheRealEyeInHandRecording) {
  const std::string d = asv::test::datasetPath("visp-3.7-franka-eye-in-hand/");
  const std::string out = (std::filesystem::temp_directory_path() / "asv_cli_poses").string();
  std::filesystem::remove_all(out);
  const CommandResult p = run("poses --images '" + d + "franka_image-%d.png' --camera " + d +
                              "franka_camera.xml --target chessboard:9x6:0.0236 --output-dir " + out + " --json");
  ASSERT_EQ(p.code, 0) << p.out;
  EXPECT_EQ(json(p)["poses"].size(), 8u);
  EXPECT_TRUE(json(p)["not_found"].empty());
  const CommandResult h = run("handeye --rMe '" + d + "franka_pose_rPe_%d.yaml' --cMo '" + out + "/pose_cPo_%d.yaml' --json");
  ASSERT_EQ(h.code, 0) << h.out;
  const nlohmann::json j = json(h);
  EXPECT_LT(j["residual"]["translation_mm"].get<double>(), 5.4122);  // ViSP's published residual
  EXPECT_LT(j["residual"]["rotation_deg"].get<double>(), 0.4559);
  EXPECT_NEAR(j["eMc"]["translation_m"][0].get<double>(), 0.057715, 1e-3);
  // Wrong target: found in no image -> degenerate (3); millimetres -> input (2).
  const CommandResult none = run("poses --images '" + d + "franka_image-%d.png' --camera " + d +
                                 "franka_camera.xml --target apriltag:36h11:0.05 --output-dir " + out + "_none --json");
  EXPECT_EQ(none.code, 3);
  const CommandResult mm = run("poses --images '" + d + "franka_image-%d.png' --camera " + d +
                               "franka_camera.xml --target chessboard:9x6:23.6 --output-dir " + out + " --json");
  EXPECT_EQ(mm.code, 2);
}

TEST(Cli, PosesFindsAnAprilGridFromKalibrsYaml) {
  // Rendered views of a Kalibr-described AprilGrid, written as PNG with a ViSP camera XML: the
  // poses asv writes are the rendering poses.
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "asv_cli_grid";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "grid.yaml") << "target_type: 'aprilgrid'\ntagCols: 5\ntagRows: 4\ntagSize: 0.03\ntagSpacing: 0.3\n";
  const asv::TargetSpec spec = asv::parseTargetSpec("aprilgrid:" + (dir / "grid.yaml").string());
  const asv::CameraModel cam(700, 1.0, 320, 240, 0.0, 640, 480);
  asv::writeVispCameraXml((dir / "camera.xml").string(), cam);
  const asv::TagRenderer renderer(spec);
  std::vector<asv::Pose> truth;
  for (int i = 1; i <= 3; ++i) {
    const asv::Pose cMo = asv::Pose(asv::Quaternion::fromAxisAngle(Eigen::Vector3d::UnitX(), M_PI) *
                                        asv::Quaternion::fromAxisAngle(Eigen::Vector3d(1, i, 0), 0.15 * i),
                                    Eigen::Vector3d(0.0, 0.0, 0.45)) *
                          asv::Pose(asv::Quaternion(), -asv::aprilGridCentre(spec));
    truth.push_back(cMo);
    vpImageIo::write(renderer.render(cam, cMo), (dir / ("img-" + std::to_string(i) + ".png")).string());
  }
  const CommandResult p = run("poses --images '" + (dir / "img-%d.png").string() + "' --camera " + (dir / "camera.xml").string() +
                              " --target aprilgrid:" + (dir / "grid.yaml").string() + " --output-dir " + (dir / "out").string() + " --json");
  ASSERT_EQ(p.code, 0) << p.out;
  ASSERT_EQ(json(p)["poses"].size(), 3u);
  for (int i = 1; i <= 3; ++i) {
    const asv::Pose got = asv::readVispPoseYaml((dir / "out" / ("pose_cPo_" + std::to_string(i) + ".yaml")).string());
    const asv::PoseDistance e = asv::distance(got, truth[static_cast<std::size_t>(i - 1)]);
    EXPECT_LT(e.translation_m, 1e-3) << i;
    EXPECT_LT(e.rotation_rad, 0.2 * M_PI / 180) << i;
  }
}

TEST(Cli, CalibrateSimJsonLayoutAndAccuracy) {
  const CommandResult r = run("calibrate-sim --views 8 --json --config " + asv::test::sourcePath("config/scenario/default.yaml"));
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = json(r);
  for (const char* k : {"eMc1", "eMc2", "c2Mc1"}) {
    expectPoseLayout(j[k]);
    EXPECT_LT(j["error"][k]["rotation_deg"].get<double>(), 0.05) << k;
    EXPECT_LT(j["error"][k]["translation_mm"].get<double>(), 0.5) << k;
  }
  EXPECT_EQ(j["views_used"].get<int>(), 8);
  EXPECT_EQ(run("calibrate-sim --views 2 --json").code, 2);
  EXPECT_EQ(run("calibrate-sim --target apriltag:36h11:0.1 --json").code, 2);
}

TEST(Cli, ActiveCamerasCalibrateSimAndACamerasNode) {
  const std::string config = asv::test::sourcePath("config/scenario/active.yaml");
  // The rig, then each camera's pan joint: axis, point and offset against the truth.
  const CommandResult r = run("calibrate-sim --views 8 --joint-settings 7 --json --config " + config);
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = json(r);
  ASSERT_EQ(j["camera_joints"].size(), 2U);
  for (const nlohmann::json& k : j["camera_joints"]) {
    EXPECT_EQ(k["views"].get<int>(), 28) << "7 settings at 4 stations";
    EXPECT_LT(k["error"]["axis_deg"].get<double>(), 0.1);
    EXPECT_LT(k["error"]["point_mm"].get<double>(), 0.5);
    EXPECT_LT(std::abs(k["error"]["zero_offset_deg"].get<double>()), 0.1);
  }
  // The paper's hemisphere with the calibrated joints at 10 settings, and the fixed rig's.
  const nlohmann::json& h = j["hemisphere"];
  EXPECT_EQ(h["points"].get<int>(), 325);
  ASSERT_EQ(h["settings"].size(), 10U);
  double worst = 0;
  for (const nlohmann::json& s : h["settings"]) {
    EXPECT_GT(s["max_error_mm"].get<double>(), 0.0);
    EXPECT_LT(s["max_error_mm"].get<double>(), 5.0);  // joint errors of hundredths of a degree
    EXPECT_NEAR(s["ratio"].get<double>(), s["max_error_mm"].get<double>() / s["fixed_rig_max_error_mm"].get<double>(), 1e-9);
    EXPECT_LE(std::abs(s["camera1_joints_deg"][0].get<double>()), 24.0 + 1e-9);  // 80 % of the 30 deg limits
    worst = std::max(worst, s["max_error_mm"].get<double>());
  }
  EXPECT_DOUBLE_EQ(h["worst_max_error_mm"].get<double>(), worst);
  EXPECT_GT(h["fixed_rig"]["max_error_mm"].get<double>(), 0.0);
  for (const nlohmann::json& s : h["settings"]) {
    EXPECT_NEAR(s["turned_ratio"].get<double>(), s["max_error_mm"].get<double>() / s["turned_fixed_rig_max_error_mm"].get<double>(), 1e-9);
  }
  EXPECT_FALSE(j.contains("active_rig"));
  // --refine-together: the joints refined together on every view of both cameras (the rig's 2 x 8,
  // and 4 x 7 per joint with the other camera looking as well), eMc1(0) and eMc2(0) held at the rig's.
  const CommandResult both = run("calibrate-sim --views 8 --joint-settings 7 --hemisphere-settings 0 --refine-together --json --config " + config);
  ASSERT_EQ(both.code, 0) << both.out;
  const nlohmann::json jt = json(both);
  const nlohmann::json& together = jt["active_rig"];
  EXPECT_LE(together["views"].get<int>(), 2 * 8 + 2 * 2 * 28);
  EXPECT_GE(together["views"].get<int>(), 2 * 8 + 2 * 28);
  EXPECT_FALSE(together["camera2_zero_refined"].get<bool>());
  for (const char* k : {"eMc1", "eMc2", "c2Mc1"}) {
    EXPECT_NEAR(together["error"][k]["rotation_deg"].get<double>(), j["error"][k]["rotation_deg"].get<double>(), 1e-9) << k;
  }
  EXPECT_LE(together["reprojection_rms_normalised"]["after"].get<double>(), together["reprojection_rms_normalised"]["before"].get<double>());
  for (const nlohmann::json& k : jt["camera_joints"]) {
    EXPECT_LT(k["error"]["axis_deg"].get<double>(), 0.1);
    EXPECT_LT(k["error"]["point_mm"].get<double>(), 0.5);
  }
  // Each joint's own fit is the same with and without the other camera's views.
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(jt["camera_joints_alone"][k]["axis_in_E"], j["camera_joints"][k]["axis_in_E"]);
    EXPECT_EQ(jt["camera_joints_alone"][k]["point_in_E_mm"], j["camera_joints"][k]["point_in_E_mm"]);
  }
  EXPECT_EQ(run("calibrate-sim --refine-zero-offsets --json --config " + config).code, 2);  // needs --refine-together
  const CommandResult bad = asv::test::runShell(std::string(ASV_EXE) + " calibrate-sim --paper-config /nonexistent/reference.yaml --config " + config + " 2>&1");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("/nonexistent/reference.yaml"), std::string::npos) << bad.out;
  EXPECT_EQ(run("calibrate-sim --joint-settings 6 --json --config " + config).code, 2);  // even: no zero setting
  // The LCM nodes run the scenario (the camera joints on channels of their own, docs/messages.md).
  const asv::test::CommandResult node =
      asv::test::runShell(std::string(ASV_EXE) + " node cameras --config " + config + " --lcm-url memq:// --duration 0.3 --json 2>&1");
  EXPECT_EQ(node.code, 0) << node.out;
}

TEST(Cli, CameraJointsFromPoseFilesAndReadings) {
  // A pan joint about a line in {E}; the camera's views of a still target at 9 readings (the
  // encoder offset by 1.5 deg), written as ViSP pose files: the command finds the line and offset.
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("asv_cli_joints_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Eigen::Vector3d u = Eigen::Vector3d(0.05, 1.0, -0.03).normalized(), p(-0.01, 0.06, 0.10);
  const asv::Pose eMc0(asv::Quaternion::fromEulerXYZ({-0.05, 0.02, 0.04}), Eigen::Vector3d(-0.0103, 0.0603, 0.1357));
  const asv::Pose c0Mo(asv::Quaternion::fromEulerXYZ({3.1, 0.1, -0.2}), Eigen::Vector3d(0.02, -0.03, 0.45));
  const asv::Pose eMo = eMc0 * c0Mo;
  const double offset_deg = 1.5;
  std::ofstream readings(dir / "readings.yaml");
  readings << "unit: deg\nreference: 4\nviews:\n";
  for (int k = 0; k < 9; ++k) {
    const double theta = (k - 4) * 3.0 * M_PI / 180.0;
    const asv::Quaternion q = asv::Quaternion::fromAxisAngle(u, theta);
    const asv::Pose about(q, p - q.rotate(p));  // the rotation about the line, in {E}
    asv::writeVispPoseYaml((dir / ("pose_cPo_" + std::to_string(k) + ".yaml")).string(), (about * eMc0).inverse() * eMo);
    readings << "  - {index: " << k << ", reading: " << std::setprecision(17) << theta * 180.0 / M_PI + offset_deg << "}\n";
  }
  readings.close();
  asv::writeVispPoseYaml((dir / "eMc.yaml").string(), eMc0);
  const std::string args = "camera-joints --cMo " + (dir / "pose_cPo_%d.yaml").string() + " --readings " + (dir / "readings.yaml").string() + " --eMc " +
                           (dir / "eMc.yaml").string();
  const CommandResult r = run(args + " --json --output " + (dir / "joint.yaml").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = json(r);
  const Eigen::Vector3d axis(j["axis_in_E"][0].get<double>(), j["axis_in_E"][1].get<double>(), j["axis_in_E"][2].get<double>());
  const Eigen::Vector3d point = 1e-3 * Eigen::Vector3d(j["point_in_E_mm"][0].get<double>(), j["point_in_E_mm"][1].get<double>(), j["point_in_E_mm"][2].get<double>());
  EXPECT_LT(std::acos(std::min(1.0, axis.dot(u))), 1e-6);
  EXPECT_LT(((point - p) - (point - p).dot(u) * u).norm(), 1e-6);  // on the true line
  EXPECT_NEAR(j["zero_offset_deg"].get<double>(), offset_deg, 1e-5);
  EXPECT_EQ(j["views"].get<int>(), 9);
  // The scenario entry it writes is one a scenario reads back.
  std::ifstream written(dir / "joint.yaml");
  const std::string entry((std::istreambuf_iterator<char>(written)), {});
  EXPECT_NE(entry.find("axis_in_E:"), std::string::npos) << entry;
  EXPECT_NE(entry.find("zero_offset_deg:"), std::string::npos) << entry;
  // Bad recordings are refused naming what is wrong: a reading without its pose file, a reference
  // that is not a view, an unknown unit.
  const auto refused = [&](const std::string& text, const std::string& expect) {
    std::ofstream(dir / "bad.yaml") << text;
    const CommandResult b = asv::test::runShell(std::string(ASV_EXE) + " camera-joints --cMo " + (dir / "pose_cPo_%d.yaml").string() + " --readings " +
                                                (dir / "bad.yaml").string() + " --eMc " + (dir / "eMc.yaml").string() + " 2>&1");
    EXPECT_EQ(b.code, 2) << text;
    EXPECT_NE(b.out.find(expect), std::string::npos) << b.out;
  };
  refused("reference: 0\nviews: [{index: 0, reading: 0}, {index: 1, reading: 3}, {index: 12, reading: 6}]\n", "view 12 has no pose file");
  refused("reference: 7\nviews: [{index: 0, reading: 0}, {index: 1, reading: 3}, {index: 2, reading: 6}]\n", "'reference'");
  refused("unit: grad\nreference: 0\nviews: [{index: 0, reading: 0}, {index: 1, reading: 3}, {index: 2, reading: 6}]\n", "deg or rad");
  refused("reference: 0\nviews: [{index: 0, reading: 0}, {index: 1, reading: .nan}, {index: 2, reading: 6}]\n", "views[1].reading");
  refused("reference: 0\nviews: [{index: 0, reading: 0}, {index: 1, reading: 3}]\n", "at least 3 views");
  refused("reference: 0\nviews: [{index: 0, reading: 0}, {index: 0, reading: 3}, {index: 2, reading: 6}]\n", "not given before");
  fs::remove_all(dir);
}

TEST(Cli, SimWritesItsReport) {
  const std::string out = (std::filesystem::temp_directory_path() / "asv_cli_sim").string();
  std::filesystem::remove_all(out);
  const CommandResult r = run("sim --json --out " + out + " --config " + asv::test::sourcePath("config/scenario/default.yaml"));
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = json(r);
  EXPECT_TRUE(j["converged"].get<bool>());
  for (const char* key : {"iterations", "sim_time_s", "max_joint_velocity_deg_s", "steps_per_second"}) EXPECT_TRUE(j.contains(key)) << key;
  // The mean step is what steps per second counts (the loop's wall time is the steps' sum, within
  // the last step's and the set-up's share); the median is at most a few times the mean.
  const double mean_step_ms = j["step_time_mean_ms"]["step_ms"].get<double>();
  EXPECT_NEAR(1000.0 / mean_step_ms, j["steps_per_second"].get<double>(), 0.1 * j["steps_per_second"].get<double>());
  EXPECT_GT(j["step_time_ms"]["step_ms"].get<double>(), 0.0);
  EXPECT_LE(j["step_time_mean_ms"]["capture_ms"].get<double>(), mean_step_ms);
  EXPECT_LT(j["final_estimated_error"]["translation_mm"].get<double>(), 0.5);
  EXPECT_TRUE(j["final_true_error"].contains("rotation_deg"));
  for (const char* f : {"report.md", "summary.json", "log.csv", "frame_last_camera1.png"}) EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
}

TEST(Cli, SimThroughLensCamerasConverges) {
  // The default scenario with both cameras behind Brown-Conrady lenses (config/scenario/lens.yaml):
  // the scene drawn through them, the tags detected and the poses solved through them. Measured:
  // 0.43 mm estimated, 0.97 mm true (0.25 mm with the paper's cameras): the detector fits straight
  // lines to edges the lens bends, which moves its corners by a few tenths of a pixel.
  const std::string out = (std::filesystem::temp_directory_path() / "asv_cli_sim_lens").string();
  std::filesystem::remove_all(out);
  const CommandResult r = run("sim --json --out " + out + " --config " + asv::test::sourcePath("config/scenario/lens.yaml"));
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = json(r);
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_LT(j["final_estimated_error"]["translation_mm"].get<double>(), 0.5);
  EXPECT_LT(j["final_true_error"]["translation_mm"].get<double>(), 1.5);
  EXPECT_LT(j["final_true_error"]["rotation_deg"].get<double>(), 0.2);
}

TEST(Cli, SimMovingTargetExitCodesAndTrackingJson) {
  // conveyor.yaml shortened to 6 s: tracking follows (exit 0), plain PBVS lags by v / lambda and
  // never gets inside the 5 mm tolerance (exit 3); --json prints the summary either way.
  const std::string config = asv::test::sourcePath("config/scenario/conveyor.yaml");
  const std::string out = (std::filesystem::temp_directory_path() / "asv_cli_track").string();
  const CommandResult t = run("sim --json --duration 6 --out " + out + " --config " + config);
  ASSERT_EQ(t.code, 0) << t.out;
  const nlohmann::json jt = json(t);
  ASSERT_TRUE(jt.contains("tracking"));
  for (const char* key : {"from_s", "to_s", "rms_translation_mm", "max_translation_mm", "rms_rotation_deg", "max_rotation_deg", "lost_steps",
                          "target_speed_m_s"}) {
    EXPECT_TRUE(jt["tracking"].contains(key)) << key;
  }
  EXPECT_EQ(jt["controller"], "tracking");
  EXPECT_DOUBLE_EQ(jt["tracking"]["to_s"].get<double>(), 6.0);
  EXPECT_NEAR(jt["tracking"]["target_speed_m_s"].get<double>(), 0.1, 1e-12);
  EXPECT_LE(jt["tracking"]["rms_translation_mm"].get<double>(), 2.0);
  EXPECT_EQ(jt["timing"]["control_rate_hz"].get<double>(), 1000.0);
  const nlohmann::json on_disk = nlohmann::json::parse(std::ifstream(out + "/summary.json"));
  EXPECT_EQ(on_disk["tracking"], jt["tracking"]);
  for (const char* f : {"tracking_error.png", "target_path.png"}) EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  const CommandResult p = run("sim --json --controller pbvs --duration 6 --out " + out + " --config " + config);
  ASSERT_EQ(p.code, 3) << p.out;
  const nlohmann::json jp = json(p);
  EXPECT_FALSE(jp["tracking"]["tracked"].get<bool>());
  EXPECT_GE(jp["tracking"]["rms_translation_mm"].get<double>(), 10 * jt["tracking"]["rms_translation_mm"].get<double>());
  // A run longer than the arm can follow is refused before it starts, naming the time.
  const CommandResult far = run("sim --json --duration 60 --out " + out + " --config " + config);
  EXPECT_EQ(far.code, 2);
  EXPECT_NE(far.out.find("out of the arm's reach"), std::string::npos) << far.out;
}

TEST(Cli, SimCompareTable) {
  const std::string out = (std::filesystem::temp_directory_path() / "asv_cli_compare").string();
  std::filesystem::remove_all(out);
  const CommandResult r = run("sim-compare --json --seeds 1 --out " + out + " --config " + asv::test::sourcePath("config/scenario/turntable.yaml"));
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = json(r);
  ASSERT_EQ(j["runs"].size(), 4u);
  for (const char* c : {"pbvs stereo", "pbvs mono", "tracking stereo", "tracking mono"}) {
    ASSERT_TRUE(j["configurations"].contains(c)) << c;
    EXPECT_EQ(j["configurations"][c]["static_converged"].get<int>(), 1) << c;
  }
  EXPECT_GE(j["pbvs_over_tracking_rms"].get<double>(), 3.0);
  EXPECT_LE(j["depth_ratio_stereo_over_mono"].get<double>(), 0.5);
  EXPECT_GT(j["depth_ratio_cramer_rao"].get<double>(), 0.2);
  EXPECT_LT(j["depth_ratio_cramer_rao"].get<double>(), 0.6);
  for (const char* f : {"compare.md", "compare.csv", "compare.json", "summary.csv"}) EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
}

TEST(Cli, SimCompareAddsGazeAgainstHeldJoints) {
  // Cameras on joints: every configuration twice, the gaze on and the joints held at their initial
  // angles (the same cameras as a fixed rig). active.yaml on a plain field, so that camera 1 alone
  // has no same-id distractor to be ambiguous about.
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("asv_cli_compare_active_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ifstream in(asv::test::sourcePath("config/scenario/active.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const std::string scene = "  scene: ../scenes/table.yaml\n";
  ASSERT_NE(yaml.find(scene), std::string::npos);
  yaml.erase(yaml.find(scene), scene.size());
  // Relative paths are the scenario's own: point them at the source tree.
  const std::string base = asv::test::sourcePath("config/scenario") + "/";
  for (std::size_t at = yaml.find("../"); at != std::string::npos; at = yaml.find("../", at + base.size() + 3)) yaml.insert(at, base);
  std::ofstream(dir / "active_plain.yaml") << yaml;
  const CommandResult r = run("sim-compare --json --seeds 1 --out " + (dir / "out").string() + " --config " + (dir / "active_plain.yaml").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = json(r);
  ASSERT_EQ(j["runs"].size(), 8u);
  for (const char* c : {"pbvs stereo", "pbvs mono", "tracking stereo", "tracking mono"}) {
    for (const char* g : {" gaze", " held"}) {
      ASSERT_TRUE(j["configurations"].contains(std::string(c) + g)) << c << g;
      EXPECT_EQ(j["configurations"][std::string(c) + g]["static_converged"].get<int>(), 1) << c << g;
    }
  }
  // The gaze keeps camera 2 on the tag: stereo in nearly every step, against about half held.
  for (const char* c : {"pbvs stereo", "tracking stereo"}) {
    const double gaze = j["configurations"][std::string(c) + " gaze"]["both_cameras_fraction"].get<double>();
    const double held = j["configurations"][std::string(c) + " held"]["both_cameras_fraction"].get<double>();
    EXPECT_GE(gaze, 0.95) << c;
    EXPECT_LT(held, gaze - 0.2) << c;
  }
  EXPECT_EQ(j["configurations"]["pbvs mono gaze"]["both_cameras_fraction"].get<double>(), 0.0);  // camera 2 unused
  int held_runs = 0;
  for (const nlohmann::json& run : j["runs"]) held_runs += run["gaze"].get<bool>() ? 0 : 1;
  EXPECT_EQ(held_runs, 4);
  fs::remove_all(dir);
}

TEST(Cli, NodeTakesACalibratedRigInsteadOfCalibrating) {
  // asv launch calibrates once and hands the rig to the estimator and the controller (--rig).
  const std::string config = asv::test::sourcePath("config/scenario/default.yaml");
  const std::string rig = (std::filesystem::temp_directory_path() / "asv_cli_node_rig.yaml").string();
  ASSERT_EQ(run("calibrate-sim --views 6 --json --output-rig " + rig + " --config " + config).code, 0);
  const CommandResult ok = run("node estimator --rig " + rig + " --config " + config + " --lcm-url memq:// --duration 0.2 --json");
  ASSERT_EQ(ok.code, 0) << ok.out;
  EXPECT_EQ(json(ok)["node"].get<std::string>(), "estimator");
  const CommandResult missing = run("node controller --rig /nonexistent/rig.yaml --config " + config + " --lcm-url memq:// --duration 0.2 --json");
  EXPECT_EQ(missing.code, 2) << missing.out;
  EXPECT_NE(missing.out.find("/nonexistent/rig.yaml"), std::string::npos) << missing.out;
}

TEST(Cli, StereoCalibrateWritesARigThatReconstructsTheBoardFromTwoImages) {
  const std::string d = ASV_OPENCV_SAMPLES_DIR;
  const std::string rig = (std::filesystem::temp_directory_path() / "asv_cli_stereo_rig.yaml").string();
  const std::string report = (std::filesystem::temp_directory_path() / "asv_cli_stereo_report").string();
  std::filesystem::remove_all(report);
  const CommandResult r = run("stereo-calibrate --left '" + d + "/left%02d.jpg' --right '" + d + "/right%02d.jpg' --target chessboard:9x6:0.030 --output-rig " +
                              rig + " --report " + report + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = json(r);
  // The report: every corner's residual in each camera, one bar per pair, the worst held-out board.
  const auto lines = [](const std::string& f) {
    std::ifstream in(f);
    return static_cast<int>(std::count(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(), '\n'));
  };
  EXPECT_EQ(lines(report + "/residuals1.csv"), 1 + 13 * 54);
  EXPECT_EQ(lines(report + "/residuals2.csv"), 1 + 13 * 54);
  EXPECT_EQ(lines(report + "/pairs.csv"), 1 + 13);
  EXPECT_EQ(lines(report + "/worst_board.csv"), 1 + 54);
  for (const char* png : {"residuals1.png", "residuals2.png", "pairs.png", "worst_board.png"}) EXPECT_TRUE(std::filesystem::exists(report + "/" + png)) << png;
  ASSERT_TRUE(j.contains("cross_validation"));  // --report implies it
  EXPECT_LE(j["cross_validation"]["worst_square_edge_rms_mm"].get<double>(), 0.65);
  EXPECT_NEAR(j["baseline_mm"].get<double>(), 99.80, 0.5);
  EXPECT_EQ(j["pairs_used"].get<int>(), 13);
  ASSERT_EQ(j["pairs_skipped"].size(), 1u);
  EXPECT_EQ(j["pairs_skipped"][0]["index"].get<int>(), 10);
  EXPECT_EQ(j["camera1"]["distortion"]["model"].get<std::string>(), "brown_conrady");
  EXPECT_EQ(j["camera1"]["distortion"]["coefficients"].size(), 5u);
  EXPECT_EQ(j["reprojection_rms_px"].size(), 2u);
  EXPECT_LE(j["joint_rms_px"].get<double>(), j["opencv"]["reprojection_rms_px"].get<double>() + 1e-9);
  EXPECT_GT(j["uncertainty"]["baseline_mm"].get<double>(), 0.0);
  EXPECT_EQ(j["uncertainty"]["camera2"]["distortion"].size(), 5u);
  EXPECT_EQ(j["per_pair"].size(), 13u);
  EXPECT_TRUE(j["c2Mc1"].contains("quaternion_wxyz"));
  const CommandResult rec = run("reconstruct --rig " + rig + " --left-image " + d + "/left03.jpg --right-image " + d +
                                "/right03.jpg --target chessboard:9x6:0.030 --json");
  ASSERT_EQ(rec.code, 0) << rec.out;
  const nlohmann::json k = json(rec);
  ASSERT_EQ(k["points_m"].size(), 54u);
  EXPECT_EQ(k["cols"].get<int>(), 9);
  EXPECT_LT(k["square_edge_rms_mm"].get<double>(), 0.65);
  EXPECT_LT(k["planarity_rms_mm"].get<double>(), 1.0);
  // The rig reconstructs pixel pairs as measured (distortion included), as the images do.
  const std::string pts = temp("asv_cli_lens_points.csv", "u1,v1,u2,v2\n300,200,250,210\n");
  const CommandResult p = run("reconstruct --rig " + rig + " --points " + pts + " --json");
  ASSERT_EQ(p.code, 0) << p.out;
  EXPECT_EQ(json(p)["points"][0]["status"].get<std::string>(), "ok");
}

TEST(Cli, StereoCalibrateRefusesBadInputByName) {
  const std::string d = ASV_OPENCV_SAMPLES_DIR;
  const std::string dir = (std::filesystem::temp_directory_path() / "asv_cli_stereo_bad").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  // Images of different sizes within a camera.
  for (int i = 1; i <= 3; ++i) {
    std::filesystem::copy_file(d + "/left0" + std::to_string(i) + ".jpg", dir + "/l" + std::to_string(i) + ".jpg");
    std::filesystem::copy_file(d + "/right0" + std::to_string(i) + ".jpg", dir + "/r" + std::to_string(i) + ".jpg");
  }
  cv::Mat half;
  cv::resize(cv::imread(d + "/left04.jpg"), half, cv::Size(320, 240));
  cv::imwrite(dir + "/l4.jpg", half);
  std::filesystem::copy_file(d + "/right04.jpg", dir + "/r4.jpg");
  const std::string target = " --target chessboard:9x6:0.030 --json";
  const CommandResult sizes = run("stereo-calibrate --left '" + dir + "/l%d.jpg' --right '" + dir + "/r%d.jpg'" + target);
  EXPECT_EQ(sizes.code, 2) << sizes.out;
  EXPECT_NE(sizes.out.find("l4.jpg"), std::string::npos) << sizes.out;
  // A pattern that matches nothing.
  const CommandResult none = run("stereo-calibrate --left '" + dir + "/x%d.jpg' --right '" + dir + "/r%d.jpg'" + target);
  EXPECT_EQ(none.code, 2) << none.out;
  EXPECT_NE(none.out.find("matches no file"), std::string::npos) << none.out;
  // Fewer than 3 usable pairs.
  std::filesystem::remove(dir + "/l4.jpg");
  std::filesystem::remove(dir + "/l3.jpg");
  const CommandResult few = run("stereo-calibrate --left '" + dir + "/l%d.jpg' --right '" + dir + "/r%d.jpg'" + target);
  EXPECT_EQ(few.code, 2) << few.out;
  EXPECT_NE(few.out.find("usable pairs"), std::string::npos) << few.out;
  // The board's squares given where its inner corners are meant (10 x 7 squares, 9 x 6 corners):
  // found in no pair, and the message says what COLSxROWS counts.
  const CommandResult squares = run("stereo-calibrate --left '" + dir + "/l%d.jpg' --right '" + dir + "/r%d.jpg' --target chessboard:10x7:0.030 --json");
  EXPECT_EQ(squares.code, 3) << squares.out;
  EXPECT_NE(squares.out.find("found in none of the 2 pairs read"), std::string::npos) << squares.out;
  EXPECT_NE(squares.out.find("a board of 10 x 7 squares is chessboard:9x6"), std::string::npos) << squares.out;
}

TEST(Cli, AnUnknownCommandIsNamedWithTheNearestOne) {
  const CommandResult typo = run("handeyes --json");
  EXPECT_EQ(typo.code, 2) << typo.out;
  EXPECT_NE(typo.out.find("unknown command 'handeyes'; did you mean 'handeye'?"), std::string::npos) << typo.out;
  const CommandResult far = run("xyzzy --json");
  EXPECT_EQ(far.code, 2) << far.out;
  EXPECT_NE(far.out.find("unknown command 'xyzzy' (asv --help lists the commands)"), std::string::npos) << far.out;
}

TEST(Cli, PosesHonourALensModelFromAnOpenCvCameraFile) {
  // OpenCV's own calibration of Bouguet's left camera (left_intrinsics.yml, Brown-Conrady): each
  // image's reprojection RMS is the one OpenCV's calibration sample stored in that file
  // (per_view_reprojection_errors, the same classic corners); the same camera without its lens
  // (written as an asv YAML with k = 0) reprojects worse on every image.
  const std::string d = ASV_OPENCV_SAMPLES_DIR;
  const std::string out = (std::filesystem::temp_directory_path() / "asv_cli_lens_poses").string();
  const CommandResult lens = run("poses --images '" + d + "/left%02d.jpg' --camera " + d + "/left_intrinsics.yml --target chessboard:9x6:0.030 --output-dir " + out + " --json");
  ASSERT_EQ(lens.code, 0) << lens.out;
  const asv::CameraModel cv = asv::readCamera(d + "/left_intrinsics.yml");
  const std::string pin = temp("asv_cli_pinhole.yaml", "fx_px: " + std::to_string(cv.fx()) + "\nmu: " + std::to_string(cv.mu()) + "\nu0_px: " +
                                                           std::to_string(cv.u0()) + "\nv0_px: " + std::to_string(cv.v0()) + "\nwidth_px: 640\nheight_px: 480\n");
  const CommandResult plain = run("poses --images '" + d + "/left%02d.jpg' --camera " + pin + " --target chessboard:9x6:0.030 --output-dir " + out + " --json");
  ASSERT_EQ(plain.code, 0) << plain.out;
  const nlohmann::json a = json(lens)["poses"], b = json(plain)["poses"];
  ASSERT_EQ(a.size(), 13u);
  ASSERT_EQ(b.size(), a.size());
  const std::vector<double> opencv = {0.192965463, 1.18204820, 0.173180386, 0.193417311, 0.159574091, 0.179683909, 0.230989486,
                                      0.241952404, 0.296267658, 0.167184874, 0.202002615, 0.381039530, 0.174401343};
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i]["reprojection_rms_px"].get<double>(), opencv[i], 0.01) << a[i]["image"];
    EXPECT_GT(b[i]["reprojection_rms_px"].get<double>(), a[i]["reprojection_rms_px"].get<double>()) << a[i]["image"];
  }
}

TEST(Cli, TrackFollowsARenderedTagThroughAVideoAndRefusesBadSources) {
  // A tag sliding across the view at constant speed, written as an MJPG AVI: the JSON holds every
  // frame, the poses near the truth, and the prediction beats holding the last pose.
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "asv_cli_track";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const asv::CameraModel cam(600.0, 1.0, 320.0, 240.0, asv::LensDistortion(), 640, 480);
  asv::writeCameraYaml((dir / "cam.yaml").string(), cam);
  const asv::TargetSpec tag = asv::parseTargetSpec("apriltag:36h11:0.1:0");
  const asv::TagRenderer renderer(tag, 0);
  const auto truth = [](int k) {
    return asv::Pose(asv::Quaternion::fromAxisAngle(Eigen::Vector3d(1, 0, 0), M_PI + 0.01 * k), Eigen::Vector3d(-0.08 + 0.004 * k, 0.01, 0.55));
  };
  {
    cv::VideoWriter w((dir / "clip.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, cv::Size(640, 480), false);
    ASSERT_TRUE(w.isOpened());
    for (int k = 0; k < 40; ++k) {
      cv::Mat m;
      vpImageConvert::convert(renderer.render(cam, truth(k)), m);
      w.write(m);
    }
  }
  const std::string common = " --camera " + (dir / "cam.yaml").string() + " --target apriltag:36h11:0.1:0";
  const CommandResult r = run("track --json --source video:" + (dir / "clip.avi").string() + common + " --output-dir " + (dir / "out").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = json(r);
  ASSERT_EQ(j["frames"].size(), 40u);
  EXPECT_EQ(j["summary"]["clock"], "container");
  EXPECT_EQ(j["summary"]["detected"], 40);
  for (int k = 0; k < 40; ++k) {
    const nlohmann::json& f = j["frames"][static_cast<std::size_t>(k)];
    EXPECT_NEAR(f["t_s"].get<double>(), k / 25.0, 1e-6);
    const Eigen::Vector3d t(f["cMo"]["translation_m"][0].get<double>(), f["cMo"]["translation_m"][1].get<double>(), f["cMo"]["translation_m"][2].get<double>());
    EXPECT_LT((t - truth(k).t).norm(), 0.003) << "frame " << k;
    if (k == 0) {
      EXPECT_TRUE(f["cMo_predicted"].is_null());
    }
    if (k > 0) expectPoseLayout(f["cMo_predicted"]);
  }
  EXPECT_LT(j["summary"]["prediction_over_constant_position"].get<double>(), 0.6);
  EXPECT_TRUE(fs::exists(dir / "out" / "frames.csv"));
  // Searched first about the tag's last place from the second frame on, found there every time;
  // the annotated video has every frame at the clip's rate, the strip eight of them.
  EXPECT_EQ(j["summary"]["region_searches"], 39);
  EXPECT_EQ(j["summary"]["found_in_region"], 39);
  EXPECT_TRUE(j["frames"][0]["region"].is_null());
  EXPECT_EQ(j["frames"][1]["region"].size(), 4u);
  {
    cv::VideoCapture annotated((dir / "out" / "annotated.avi").string());
    ASSERT_TRUE(annotated.isOpened());
    EXPECT_NEAR(annotated.get(cv::CAP_PROP_FPS), 25.0, 0.01);
    int n = 0;
    for (cv::Mat m; annotated.read(m);) {
      EXPECT_EQ(m.channels(), 3);
      ++n;
    }
    EXPECT_EQ(n, 40);
    const cv::Mat strip = cv::imread((dir / "out" / "strip.png").string());
    EXPECT_EQ(strip.cols, 4 * 320);
    EXPECT_EQ(strip.rows, 2 * 240);
  }
  // --whole-images: no region searched, the same frames found.
  const nlohmann::json whole = json(run("track --json --whole-images --source video:" + (dir / "clip.avi").string() + common));
  EXPECT_EQ(whole["summary"]["region_searches"], 0);
  EXPECT_EQ(whole["summary"]["detected"], 40);
  // The filter: imm by default, cv and ca on request, the same poses measured; another refused.
  EXPECT_EQ(j["summary"]["filter"], "imm");
  for (const char* f : {"cv", "ca"}) {
    const nlohmann::json other = json(run(std::string("track --json --filter ") + f + " --source video:" + (dir / "clip.avi").string() + common));
    EXPECT_EQ(other["summary"]["filter"], f);
    EXPECT_EQ(other["frames"][5]["cMo"], j["frames"][5]["cMo"]);
    EXPECT_LT(other["summary"]["prediction_over_constant_position"].get<double>(), 0.6) << f;
  }
  EXPECT_EQ(run("track --filter kalman --source video:" + (dir / "clip.avi").string() + common).code, 2);
  // Another tag id is never found: exit 3; bad sources exit 2 naming them.
  EXPECT_EQ(run("track --source video:" + (dir / "clip.avi").string() + " --camera " + (dir / "cam.yaml").string() + " --target apriltag:36h11:0.1:7").code, 3);
  const CommandResult absent = run("track --json --source v4l2:/dev/video_asv_absent" + common);
  EXPECT_EQ(absent.code, 2);
  EXPECT_NE(absent.out.find("/dev/video_asv_absent"), std::string::npos) << absent.out;
  EXPECT_EQ(run("track --source images:" + (dir / "none-%d.png").string() + common).code, 2);
  // Two cameras: the second's video and the rig; every frame paired and its pose from both.
  const asv::Pose c2Mc1(asv::Quaternion::fromAxisAngle(Eigen::Vector3d::UnitY(), -0.05), Eigen::Vector3d(-0.1, 0.0, 0.0));
  asv::saveRig((dir / "rig.yaml").string(), {asv::StereoRig(cam, cam, c2Mc1), std::nullopt, std::nullopt});
  {
    cv::VideoWriter w((dir / "clip2.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, cv::Size(640, 480), false);
    for (int k = 0; k < 40; ++k) {
      cv::Mat m;
      vpImageConvert::convert(renderer.render(cam, c2Mc1 * truth(k)), m);
      w.write(m);
    }
  }
  const CommandResult st = run("track --json --source video:" + (dir / "clip.avi").string() + " --source2 video:" + (dir / "clip2.avi").string() +
                               " --rig " + (dir / "rig.yaml").string() + " --target apriltag:36h11:0.1:0");
  ASSERT_EQ(st.code, 0) << st.out;
  const nlohmann::json s2 = json(st);
  EXPECT_EQ(s2["summary"]["unpaired"], nlohmann::json::array({0, 0}));
  EXPECT_EQ(s2["frames"].size(), 40u);
  for (const nlohmann::json& f : s2["frames"]) EXPECT_TRUE(f["stereo"].get<bool>()) << f["index"];
  // --source2 without --rig, or --camera with both: refused.
  EXPECT_EQ(run("track --source video:" + (dir / "clip.avi").string() + " --source2 video:" + (dir / "clip2.avi").string() + common).code, 2);
}
