// SPDX-License-Identifier: GPL-2.0-or-later
// asv track: a target followed through real frames (images, a video, a camera), its pose
// filtered and predicted before each frame is used (lib/servo/footage_tracker.h).
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "capture/frame_source.h"
#include "common.h"
#include "geometry/error.h"
#include "json/json.h"
#include "report/track_report.h"
#include "servo/footage_tracker.h"

namespace asv::app {
namespace {

struct TrackOptions {
  std::string source, source2, camera, rig, target, filter = "imm", output_dir;
  int ahead = 3;
  double max_skew_ms = 10.0;
  bool whole_images = false;
};

void printSummary(const TrackSummary& s, const FrameSource& source, int ahead) {
  std::cout << std::fixed << std::setprecision(3) << source.name() << " (times: " << toString(source.clock()) << "): " << s.frames
            << " frames read, target in " << s.detected << ", " << s.skipped << " skipped\n"
            << "filter " << toString(s.filter) << ", prediction one frame ahead: median " << s.prediction_median_px << " px, RMS " << s.prediction_rms_px
            << " px; holding the last pose: median " << s.constant_position_median_px << " px (ratio " << s.ratio << ", " << s.scored
            << " frames)\n"
            << ahead << " frames ahead: median " << s.ahead_median_px << " px\n"
            << "searched first about the target's last place: " << s.region_searches << " frames, found there in " << s.found_in_region << "\n";
  for (const SkippedFrame& k : source.skipped()) std::cout << "skipped frame " << k.index << ": " << k.reason << "\n";
}

}  // namespace

void addTrack(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  auto opt = std::make_shared<TrackOptions>();
  state->app = root.add_subcommand("track", "Follow a target through real frames: its pose in each, filtered, and predicted before the frame is used");
  state->app->add_option("--source", opt->source, "images:PATTERN[?fps=F] | video:FILE[?fps=F] | v4l2:/dev/videoN[?width=W&height=H&fps=F] | dc1394:GUID")->required();
  state->app->add_option("--camera", opt->camera, "Camera file: asv YAML, ViSP XML, OpenCV FileStorage or Kalibr camchain (one camera)");
  state->app->add_option("--source2", opt->source2, "The second camera's frames (with --rig): pairs by capture time, poses from both");
  state->app->add_option("--rig", opt->rig, "Rig file of the two cameras (camera1 = --source, camera2 = --source2, c2Mc1)");
  state->app->add_option("--max-skew-ms", opt->max_skew_ms, "Two sources: frames further apart in time are not paired")->check(CLI::Range(0.0, 1000.0));
  state->app->add_option("--target", opt->target, "chessboard:COLSxROWS:SQUARE_M | apriltag:36h11:SIZE_M[:ID] | aprilgrid:COLSxROWS:TAG_M:SPACING")->required();
  state->app->add_option("--filter", opt->filter, "Motion model of the Kalman filter: cv (constant velocity, the simulation's), ca (constant "
                                                "acceleration) or imm (the two interacting)")
      ->check(CLI::IsMember({"cv", "ca", "imm"}))
      ->capture_default_str();
  state->app->add_option("--ahead", opt->ahead, "Second prediction's horizon in frames (the delay a loop bridges)")->check(CLI::Range(1, 100));
  state->app->add_flag("--whole-images", opt->whole_images, "Search every frame whole (default: first about where the target was)");
  state->app->add_option("--output-dir", opt->output_dir, "Write frames.csv, the plots, annotated.avi and strip.png there");
  state->app->add_flag("--json", state->json, "Print one JSON object: frames and summary");
  state->run = [state, opt]() {
    // (The library says which of --camera and --source2 / --rig is missing.)
    FootageRequest request{opt->source, opt->camera, opt->source2, opt->rig, opt->target, {}, opt->max_skew_ms * 1e-3, {}};
    request.options.ahead = opt->ahead;
    request.options.region = !opt->whole_images;
    request.options.filter = footageFilter(parseMotionModel(opt->filter));
    std::unique_ptr<report::TrackReport> out_dir;
    if (!opt->output_dir.empty()) {
      out_dir = std::make_unique<report::TrackReport>(opt->output_dir);
      request.on_frame = [&out_dir](const CapturedFrame& f, const TrackedFrame& t) { out_dir->add(f, t); };
    }
    const FootageRun run = runFootage(request);
    const TrackSummary& s = run.summary;
    if (out_dir) out_dir->finish(run.frames);
    if (s.detected == 0) {
      throw DegenerateError("the target was found in none of the " + std::to_string(s.frames) + " frames of " + opt->source +
                            targetNotFoundHint(parseTargetSpec(opt->target)));
    }
    if (state->json) {
      printJson(json::footageRun(run, opt->ahead));
      return 0;
    }
    printSummary(s, run.first(), opt->ahead);
    if (run.pairs) std::cout << "unpaired frames: " << run.pairs->unpaired(1) << " of camera 1, " << run.pairs->unpaired(2) << " of camera 2\n";
    return 0;
  };
  out.push_back(std::move(cmd));
}

}  // namespace asv::app
