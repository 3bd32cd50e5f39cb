// SPDX-License-Identifier: GPL-2.0-or-later
#include "report/track_report.h"

#include <algorithm>
#include <filesystem>
#include <optional>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <visp3/core/vpImageConvert.h>

#include "geometry/error.h"
#include "report/plot.h"

namespace asv::app::report {

struct TrackReport::Impl {
  std::string dir;
  cv::VideoWriter video;
  // The first frame waits for the second, whose time gives the video's rate.
  std::optional<cv::Mat> first;
  double first_t_s = 0.0;
  void write(const cv::Mat& bgr, double fps) {
    if (!video.isOpened()) {
      const std::string file = dir + "/annotated.avi";
      if (!video.open(file, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, bgr.size(), true)) {
        throw Error("cannot write " + file + " (OpenCV's MJPG writer)");
      }
    }
    video.write(bgr);
  }
  // Frames for the strip at a quarter of their area: every stride-th frame, at most kKept of them
  // (at kKept, every other one dropped and the stride doubled), so that any length is spanned.
  static constexpr std::size_t kKept = 16;
  std::vector<cv::Mat> kept;
  long added = 0, stride = 1;
};

namespace {

cv::Mat annotated(const CapturedFrame& frame, const TrackedFrame& t) {
  cv::Mat gray, bgr;
  vpImageConvert::convert(frame.image, gray);
  cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
  if (t.region) cv::rectangle(bgr, cv::Point(t.region->x0, t.region->y0), cv::Point(t.region->x1 - 1, t.region->y1 - 1), cv::Scalar(255, 128, 0), 1);
  for (const Eigen::Vector2d& p : t.detected_px) cv::circle(bgr, cv::Point2d(p.x(), p.y()), 4, cv::Scalar(0, 200, 0), 1, cv::LINE_AA);
  for (const Eigen::Vector2d& p : t.predicted_px) {
    cv::drawMarker(bgr, cv::Point2d(p.x(), p.y()), cv::Scalar(0, 0, 255), cv::MARKER_CROSS, 8, 1, cv::LINE_AA);
  }
  const std::string label = "frame " + std::to_string(t.index) + (t.detected ? "" : "  target not found") +
                            (t.prediction_error_px ? "  prediction " + std::to_string(*t.prediction_error_px).substr(0, 5) + " px" : "");
  cv::putText(bgr, label, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  return bgr;
}

void writeCsv(const std::string& file, const std::vector<TrackedFrame>& frames) {
  std::ofstream csv = openOut(file);
  csv << "index,t_s,detected,x_m,y_m,z_m,filtered_x_m,filtered_y_m,filtered_z_m,prediction_error_px,ahead_error_px,constant_position_error_px\n";
  const auto cell = [](const std::optional<double>& v) { return v ? std::to_string(*v) : std::string(); };
  for (const TrackedFrame& f : frames) {
    csv << f.index << ',' << f.t_s << ',' << (f.detected ? 1 : 0);
    for (int k = 0; k < 3; ++k) csv << ',' << (f.cMo ? std::to_string(f.cMo->t[k]) : "");
    for (int k = 0; k < 3; ++k) csv << ',' << (f.cMo_filtered ? std::to_string(f.cMo_filtered->t[k]) : "");
    csv << ',' << cell(f.prediction_error_px) << ',' << cell(f.ahead_error_px) << ',' << cell(f.constant_position_error_px) << '\n';
  }
}

}  // namespace

TrackReport::TrackReport(const std::string& dir) : impl_(std::make_unique<Impl>()) {
  std::filesystem::create_directories(dir);
  impl_->dir = dir;
}

TrackReport::~TrackReport() = default;

void TrackReport::add(const CapturedFrame& frame, const TrackedFrame& tracked) {
  const cv::Mat bgr = annotated(frame, tracked);
  Impl& m = *impl_;
  if (m.added == 0) {
    m.first = bgr;
    m.first_t_s = frame.t_s;
  } else if (m.first) {
    const double dt = frame.t_s - m.first_t_s;
    const double fps = dt > 0 ? std::clamp(1.0 / dt, 1.0, 240.0) : 30.0;
    m.write(*m.first, fps);
    m.write(bgr, fps);
    m.first.reset();
  } else {
    m.write(bgr, 30.0);
  }
  if (m.added++ % m.stride != 0) return;
  cv::Mat small;
  cv::resize(bgr, small, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  m.kept.push_back(small);
  if (m.kept.size() == Impl::kKept) {
    for (std::size_t k = 0; 2 * k < m.kept.size(); ++k) m.kept[k] = m.kept[2 * k];
    m.kept.resize(Impl::kKept / 2);
    m.stride *= 2;
  }
}

void TrackReport::finish(const std::vector<TrackedFrame>& frames) {
  Impl& m = *impl_;
  if (m.first) m.write(*m.first, 30.0);
  m.video.release();
  writeCsv(m.dir + "/frames.csv", frames);
  Plotter plotter(m.dir);
  plotter.plot("position", "set title \"target position in the camera frame\"\nset xlabel \"t (s)\"\nset ylabel \"m\"\n"
                           "plot for [c=4:6] 'frames.csv' using 2:c with points title columnhead, for [c=7:9] 'frames.csv' using 2:c with lines title columnhead");
  plotter.plot("prediction_error", "set title \"predicted against detected points\"\nset xlabel \"t (s)\"\nset ylabel \"mean error (px)\"\n"
                                   "plot for [c=10:12] 'frames.csv' using 2:c with linespoints title columnhead");
  if (m.kept.empty()) return;
  // Eight frames evenly spaced (or all, if fewer), four to a row.
  const std::size_t n = std::min<std::size_t>(8, m.kept.size());
  std::vector<cv::Mat> rows, row;
  for (std::size_t k = 0; k < n; ++k) {
    row.push_back(m.kept[n == 1 ? 0 : k * (m.kept.size() - 1) / (n - 1)]);
    if (row.size() == 4 || k + 1 == n) {
      while (row.size() < 4 && rows.size() > 0) row.push_back(cv::Mat::zeros(row[0].size(), row[0].type()));
      cv::Mat r;
      cv::hconcat(row, r);
      rows.push_back(r);
      row.clear();
    }
  }
  cv::Mat strip;
  cv::vconcat(rows, strip);
  const std::string file = m.dir + "/strip.png";
  if (!cv::imwrite(file, strip)) throw Error("cannot write " + file);
}

}  // namespace asv::app::report
