// SPDX-License-Identifier: GPL-2.0-or-later
// asv sim: the dual-camera PBVS servo simulation, with a report (plots, frames, summary.json).
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <opencv2/imgproc.hpp>
#include <visp3/core/vpImageConvert.h>
#include <visp3/io/vpImageIo.h>

#include "common.h"
#include "geometry/error.h"
#include "messaging/node.h"
#include "servo/simulation.h"
#include "vision/detector.h"

namespace asv::app {
namespace {

void writeFrame(const std::string& file, const vpImage<unsigned char>& I, const TargetSpec& spec) {
  cv::Mat gray, color;
  vpImageConvert::convert(I, gray);
  cv::cvtColor(gray, color, cv::COLOR_GRAY2BGR);
  AprilTagDetector detector(spec, true);
  for (const TagDetection& d : detector.detect(I)) {
    for (std::size_t k = 0; k < d.corners.size(); ++k) {
      const auto& a = d.corners[k];
      const auto& b = d.corners[(k + 1) % d.corners.size()];
      cv::line(color, cv::Point2d(a.x(), a.y()), cv::Point2d(b.x(), b.y()), cv::Scalar(0, 0, 255), 2);
    }
    cv::putText(color, "id " + std::to_string(d.id), cv::Point2d(d.corners[0].x(), d.corners[0].y()), cv::FONT_HERSHEY_SIMPLEX, 1.0,
                cv::Scalar(0, 255, 0), 2);
  }
  vpImage<vpRGBa> out;
  vpImageConvert::convert(color, out);
  vpImageIo::write(out, file);
}

}  // namespace

void addSim(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  struct Options {
    std::string config = defaultConfig("scenario/default.yaml");
    std::string out_dir = "out/sim";
    std::string lcm_url;
    bool lcm_images = false;
    std::vector<std::string> channels;
  };
  auto opt = std::make_shared<Options>();
  state->app = root.add_subcommand("sim", "Dual-camera PBVS of the 6R arm on an AprilTag (renders, detects, stereo pose, vpServo)");
  state->app->add_option("--config", opt->config, "Scenario YAML")->capture_default_str();
  state->app->add_option("--out", opt->out_dir, "Report directory (report.md, summary.json, plots, frames)")->capture_default_str();
  state->app->add_option("--lcm-url", opt->lcm_url,
                          "Mirror every message of the run onto this LCM URL, on the nodes' channels (e.g. file://out/sim.lcmlog?mode=w)");
  state->app->add_flag("--lcm-images", opt->lcm_images, "With --lcm-url: also publish the raw frames (image_t)");
  state->app->add_option("--channel", opt->channels, "Override a channel name, KEY=NAME (see asv node --help)");
  state->app->add_flag("--json", state->json, "Print summary.json on stdout");
  state->run = [state, opt]() {
    const Scenario sc = loadScenario(opt->config);
    msg::Channels channels;
    for (const std::string& c : opt->channels) channels.set(c);
    std::unique_ptr<lcm::LCM> lcm;
    std::unique_ptr<msg::LcmMirror> mirror;
    if (!opt->lcm_url.empty()) {
      lcm = std::make_unique<lcm::LCM>(msg::receiveUrl(opt->lcm_url));
      if (!lcm->good()) throw InputError("--lcm-url '" + opt->lcm_url + "': LCM cannot open it");
      mirror = std::make_unique<msg::LcmMirror>(*lcm, channels, opt->lcm_images);
    }
    SimulationResult r;
    {
      ProgressBar bar("sim", !state->json);
      r = runSimulation(sc, [&](int d, int t) { bar.update(d, t); }, mirror.get());
    }
    const std::string dir = opt->out_dir;
    std::filesystem::create_directories(dir);
    const StepLog& last = r.log.back();
    const auto err = [](double t_mm, double r_deg) { return nlohmann::json{{"translation_mm", t_mm}, {"rotation_deg", r_deg}}; };
    std::map<std::string, int> states;
    for (const StepLog& l : r.log) ++states[toString(l.state)];
    const nlohmann::json summary{{"scenario", sc.name},
                                 {"converged", r.converged},
                                 {"iterations", r.iterations},
                                 {"sim_time_s", r.sim_time_s},
                                 {"final_estimated_error", err(last.estimated_translation_mm, last.estimated_rotation_deg)},
                                 {"final_true_error", err(last.true_translation_mm, last.true_rotation_deg)},
                                 {"max_joint_velocity_deg_s", r.max_joint_velocity_deg_s},
                                 {"steps_per_second", r.iterations / std::max(r.wall_time_s, 1e-9)},
                                 {"states", states},
                                 {"calibration", sc.calibration_note}};
    {
      std::ofstream f(dir + "/summary.json");
      f << std::setprecision(10) << summary.dump(2) << "\n";
      std::ofstream c(dir + "/log.csv");
      c << std::setprecision(10) << "time_s,state,tags_seen,est_t_mm,est_r_deg,true_t_mm,true_r_deg,vx,vy,vz,wx,wy,wz,cam_x_m,cam_y_m,cam_z_m";
      for (std::size_t j = 0; j < sc.robot.dof(); ++j) c << ",q" << j + 1 << "_deg";
      c << "\n";
      for (const StepLog& l : r.log) {
        c << l.time_s << "," << toString(l.state) << "," << l.tags_seen << "," << l.estimated_translation_mm << "," << l.estimated_rotation_deg
          << "," << l.true_translation_mm << "," << l.true_rotation_deg;
        for (int k = 0; k < 6; ++k) c << "," << l.v_c[k];
        c << "," << l.camera_position_m.x() << "," << l.camera_position_m.y() << "," << l.camera_position_m.z();
        for (Eigen::Index j = 0; j < l.q.size(); ++j) c << "," << l.q[j] * 180.0 / M_PI;
        c << "\n";
      }
      std::ofstream lim(dir + "/limits.csv");
      lim << "joint,min_deg,max_deg\n";
      for (std::size_t j = 0; j < sc.robot.dof(); ++j) {
        lim << j + 1 << "," << sc.robot.joints()[j].limits.position_min * 180 / M_PI << "," << sc.robot.joints()[j].limits.position_max * 180 / M_PI << "\n";
      }
    }
    TargetSpec spec;
    spec.kind = TargetSpec::Kind::AprilTag;
    spec.family = "36h11";
    spec.tag_size_m = sc.tag_size_m;
    writeFrame(dir + "/frame_first_camera1.png", r.first1, spec);
    writeFrame(dir + "/frame_first_camera2.png", r.first2, spec);
    writeFrame(dir + "/frame_last_camera1.png", r.last1, spec);
    writeFrame(dir + "/frame_last_camera2.png", r.last2, spec);
    std::string failures;
    const auto plot = [&](const std::string& name, const std::string& body) {
      std::string reason;
      const std::string script = "set terminal pngcairo size 1000,600\nset output '" + dir + "/" + name +
                                 ".png'\nset datafile separator ','\nset key autotitle columnhead\nset grid\n" + body;
      if (runGnuplot(dir + "/" + name + ".gp", script, reason)) return "![" + name + "](" + name + ".png)";
      failures += name + ": " + reason + "\n";
      return std::string("(plot not written: ") + reason + ")";
    };
    const std::string log = dir + "/log.csv";
    const std::string p_err = plot("error", "set title 'PBVS error'\nset xlabel 'time (s)'\nset ylabel 'translation (mm)'\nset y2label 'rotation (deg)'\nset y2tics\nset logscale y\nset logscale y2\n"
                                   "plot '" + log + "' using 1:4 with lines lw 2 title 'estimated |t|', '' using 1:6 with lines dt 2 lw 2 title 'true |t|', "
                                   "'' using 1:5 axes x1y2 with lines lw 2 title 'estimated theta', '' using 1:7 axes x1y2 with lines dt 2 lw 2 title 'true theta'\n");
    const std::string p_vel = plot("velocity", "set title 'Camera velocity (camera 1 frame)'\nset xlabel 'time (s)'\nset ylabel 'm/s, rad/s'\n"
                                   "plot for [k=8:13] '" + log + "' using 1:k with lines lw 2\n");
    const std::string p_q = plot("joints", "set title 'Joint positions (limits: ±' . 'see limits.csv)'\nset xlabel 'time (s)'\nset ylabel 'deg'\n"
                                 "plot for [k=17:22] '" + log + "' using 1:k with lines lw 2\n");
    const std::string p_path = plot("path", "set title 'Camera 1 path in {R} (PBVS: a straight line expected)'\nset xlabel 'x (m)'\nset ylabel 'y (m)'\nset zlabel 'z (m)'\nset view 60,30\n"
                                    "splot '" + log + "' using 14:15:16 with linespoints pt 7 ps 0.4 title 'camera 1'\n");
    std::ofstream md(dir + "/report.md");
    md << std::setprecision(4) << "# asv sim: " << sc.name << "\n\nScenario: `" << opt->config << "`. The renderer uses the TRUE rig, "
       << "the controller the calibrated one (" << sc.calibration_note << "); camera " << 1.0 / sc.dt_s
       << " Hz, control at camera rate.\n\n"
       << "| figure | value |\n|---|---|\n| converged | " << (r.converged ? "yes" : "no") << " |\n| iterations | " << r.iterations
       << " |\n| simulated time | " << r.sim_time_s << " s |\n| final estimated error | " << last.estimated_translation_mm << " mm, "
       << last.estimated_rotation_deg << " deg (thresholds " << sc.converged_translation_mm << " mm, " << sc.converged_rotation_deg
       << " deg) |\n| final TRUE error | " << last.true_translation_mm << " mm, " << last.true_rotation_deg << " deg |\n"
       << "| max joint velocity | " << r.max_joint_velocity_deg_s << " deg/s |\n| steps per second | " << summary["steps_per_second"].get<double>()
       << " |\n| states | " << nlohmann::json(states).dump() << " |\n\n"
       << p_err << "\n\n" << p_vel << "\n\n" << p_q << "\n\n" << p_path << "\n\n"
       << "First frames (detections in red):\n\n![c1](frame_first_camera1.png) ![c2](frame_first_camera2.png)\n\n"
       << "Last frames:\n\n![c1](frame_last_camera1.png) ![c2](frame_last_camera2.png)\n\nData: `log.csv`, `summary.json`, `limits.csv`.\n";
    if (!failures.empty()) md << "\nPlots not written:\n\n```\n" << failures << "```\n";
    if (state->json) {
      printJson(summary);
    } else {
      std::ostringstream estimated;
      estimated << std::setprecision(4);
      if (std::isfinite(last.estimated_translation_mm)) {
        estimated << last.estimated_translation_mm << " mm / " << last.estimated_rotation_deg << " deg";
      } else {
        estimated << "none (" << toString(last.state) << ": no camera sees the tag)";
      }
      std::cout << std::setprecision(4) << (r.converged ? "converged" : "NOT converged") << " after " << r.iterations << " steps ("
                << r.sim_time_s << " s); final estimated error " << estimated.str() << ", true " << last.true_translation_mm << " mm / "
                << last.true_rotation_deg << " deg\nreport: " << dir << "/report.md\n";
    }
    return r.converged ? 0 : 3;
  };
  out.push_back(std::move(cmd));
}

}  // namespace asv::app
