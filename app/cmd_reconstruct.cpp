// SPDX-License-Identifier: GPL-2.0-or-later
// asv reconstruct: 3D points in C1 from pixel pairs, or a target's corners from two images, with a
// calibrated stereo rig.
#include <array>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "common.h"
#include "geometry/error.h"
#include "servo/stereo_images.h"
#include "stereo/rig_io.h"

namespace asv::app {
namespace {

struct PixelPair {
  Eigen::Vector2d uv1, uv2;
};

/// CSV with columns u1,v1,u2,v2 (px, ViSP convention); '#' comments and one header line allowed.
std::vector<PixelPair> readPointsCsv(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file + ": cannot open points file (missing or unreadable)");
  std::vector<PixelPair> out;
  std::string line;
  int line_no = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    const char first = line[line.find_first_not_of(" \t")];
    if (out.empty() && !header_seen && std::string("+-.0123456789").find(first) == std::string::npos) {
      header_seen = true;  // e.g. "u1,v1,u2,v2"
      continue;
    }
    const std::vector<double> v = parseList(line, file + ":" + std::to_string(line_no));
    if (v.size() != 4) {
      throw InputError(file + ":" + std::to_string(line_no) + ": expected 4 values u1,v1,u2,v2 (px), got " +
                       std::to_string(v.size()));
    }
    out.push_back({{v[0], v[1]}, {v[2], v[3]}});
  }
  if (out.empty()) throw InputError(file + ": no points (expected lines u1,v1,u2,v2)");
  return out;
}

/// The target's corners from two images, reconstructed with the rig.
int runImages(const StereoRig& rig, const std::string& left, const std::string& right, const std::string& target,
              const std::string& corners, const StereoOptions& opt, bool json) {
  const TargetSpec spec = parseTargetSpec(target);
  const ImagePairReconstruction r = reconstructImagePair(rig, left, right, spec, parseChessboardCorners(corners), opt.method);
  nlohmann::json pts = nlohmann::json::array(), status = nlohmann::json::array();
  for (std::size_t i = 0; i < r.points_m.size(); ++i) {
    pts.push_back({r.points_m[i].x(), r.points_m[i].y(), r.points_m[i].z()});
    status.push_back(toString(r.status[i]));
  }
  nlohmann::json j = {{"points_m", pts},
                      {"status", status},
                      {"count", r.points_m.size()},
                      {"square_edge_rms_mm", r.errors.square_edge_rms_mm},
                      {"planarity_rms_mm", r.errors.planarity_rms_mm},
                      {"edges", r.errors.edges},
                      {"right_corners_reordered", r.reordered},
                      {"target", target}};
  if (spec.kind == TargetSpec::Kind::Chessboard) j["cols"] = spec.cols;
  if (json) {
    printJson(j);
    return 0;
  }
  std::cout << "x_m,y_m,z_m,status\n" << std::setprecision(12);
  for (std::size_t i = 0; i < r.points_m.size(); ++i) {
    std::cout << r.points_m[i].x() << "," << r.points_m[i].y() << "," << r.points_m[i].z() << "," << toString(r.status[i]) << "\n";
  }
  std::cerr << "square edges RMS " << r.errors.square_edge_rms_mm << " mm over " << r.errors.edges << " edges, planarity RMS "
            << r.errors.planarity_rms_mm << " mm\n";
  return 0;
}

}  // namespace

void addReconstruct(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  state->app = root.add_subcommand("reconstruct", "Reconstruct 3D points (in camera 1) with a stereo rig: pixel pairs, or a target in two images");
  auto rig_file = std::make_shared<std::string>();
  auto points_file = std::make_shared<std::string>();
  auto method = std::make_shared<std::string>("auto");
  auto threshold = std::make_shared<double>(StereoOptions{}.near_singular_threshold);
  state->app->add_option("--rig", *rig_file, "Stereo rig YAML (camera1, camera2, c2Mc1)")->required();
  auto images = std::make_shared<std::array<std::string, 4>>();  // left, right, target, corners
  (*images)[3] = "sb";
  CLI::Option* points_opt = state->app->add_option("--points", *points_file, "CSV of pixel pairs u1,v1,u2,v2 (px as measured, distortion included; ViSP convention)");
  CLI::Option* left_opt = state->app->add_option("--left-image", (*images)[0], "Camera 1's image of the target (instead of --points)");
  state->app->add_option("--right-image", (*images)[1], "Camera 2's image of the target")->needs(left_opt);
  state->app->add_option("--target", (*images)[2], "With the images: chessboard:COLSxROWS:SQUARE_M | aprilgrid:...")->needs(left_opt);
  state->app->add_option("--corners", (*images)[3], "Chessboard corners: sb | classic")->check(CLI::IsMember({"sb", "classic"}))->capture_default_str();
  points_opt->excludes(left_opt);
  state->app->add_option("--method", *method, "paper (eq 21) | lsq | optimal | auto")
      ->check(CLI::IsMember({"paper", "lsq", "optimal", "auto"}))
      ->capture_default_str();
  state->app->add_option("--near-singular", *threshold, "Conditioning below which a point is near-singular")->capture_default_str();
  state->app->add_flag("--json", state->json, "Print one JSON object");
  state->run = [state, rig_file, points_file, method, threshold, images]() {
    const RigFile rig = loadRig(*rig_file);
    StereoOptions opt;
    opt.method = parseStereoMethod(*method);
    opt.near_singular_threshold = *threshold;
    if (!(*images)[0].empty()) {
      if ((*images)[1].empty() || (*images)[2].empty()) throw InputError("--left-image needs --right-image and --target");
      return runImages(rig.rig, (*images)[0], (*images)[1], (*images)[2], (*images)[3], opt, state->json);
    }
    if (points_file->empty()) throw InputError("give --points PIX.csv, or --left-image, --right-image and --target");
    const std::vector<PixelPair> pairs = readPointsCsv(*points_file);
    std::map<std::string, int> counts;
    nlohmann::json pts = nlohmann::json::array();
    if (!state->json) std::cout << "x_m,y_m,z_m,status,conditioning,method\n" << std::setprecision(12);
    for (const PixelPair& pp : pairs) {
      const StereoPoint p = reconstruct(rig.rig, pp.uv1, pp.uv2, opt);
      ++counts[toString(p.status)];
      if (state->json) {
        pts.push_back({{"P_c1_m", {p.P_c1.x(), p.P_c1.y(), p.P_c1.z()}},
                       {"status", toString(p.status)},
                       {"conditioning", p.conditioning},
                       {"method", toString(p.method)},
                       {"a", p.a},
                       {"b_minus_c", p.b - p.c}});
      } else {
        std::cout << p.P_c1.x() << "," << p.P_c1.y() << "," << p.P_c1.z() << "," << toString(p.status) << ","
                  << p.conditioning << "," << toString(p.method) << "\n";
      }
    }
    if (state->json) printJson({{"points", pts}, {"count", pairs.size()}, {"status_counts", counts}, {"method", *method}});
    return 0;
  };
  out.push_back(std::move(cmd));
}

}  // namespace asv::app
