// SPDX-License-Identifier: GPL-2.0-or-later
// asv handeye: hand-eye calibration from ViSP pose files; asv compare: every solver on the same data.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "calibration/compare.h"
#include "calibration/cross_validation.h"
#include "calibration/verdict.h"
#include "calibration/dataset_io.h"
#include "calibration/synthetic.h"
#include "common.h"
#include "geometry/error.h"
#include "geometry/units.h"

namespace asv::app {
namespace {

struct PoseInputs {
  std::string rMe_pattern, cMo_pattern;
  bool eye_to_hand = false;
};

void addPoseInputs(CLI::App* app, PoseInputs& in, bool required) {
  auto* r = app->add_option("--rMe", in.rMe_pattern,
                            "Robot poses, ViSP vpPoseVector YAML with one %d index (e.g. DIR/pose_fPe_%d.yaml)");
  auto* c = app->add_option("--cMo", in.cMo_pattern,
                            "Target-in-camera poses, same index (e.g. DIR/pose_cPo_%d.yaml)");
  if (required) {
    r->required();
    c->required();
  }
  app->add_flag("--eye-to-hand", in.eye_to_hand,
                "Fixed camera, target on the hand: --rMe are pose_rPe files, --cMo the target-on-hand poses in the camera");
}

std::string list(const std::vector<int>& v) {
  std::ostringstream s;
  for (std::size_t i = 0; i < v.size(); ++i) s << (i ? "," : "") << v[i];
  return s.str();
}

PosePairs loadPairs(const PoseInputs& in, bool json) {
  PosePairs p = readPosePairs(in.rMe_pattern, in.cMo_pattern);
  if (!json) {
    if (!p.only_first.empty()) std::cerr << "asv: skipped indices " << list(p.only_first) << ": no camera pose file\n";
    if (!p.only_second.empty()) std::cerr << "asv: skipped indices " << list(p.only_second) << ": no robot pose file\n";
  }
  return p;
}

/// The held-out table: each row's median (and, with `all_views`, nothing more: the per-view
/// errors are of the reference row), then the reference row's views with their score.
void printCrossValidation(std::ostream& os, const CrossValidation& cv, const std::vector<int>& indices, bool all_rows) {
  os << std::fixed << std::setprecision(4) << "held-out error (leave one view out, predict its cMo from its robot pose), median over "
     << cv.outlier_score.size() << " folds:\n";
  for (const CrossValidationRow& row : cv.rows) {
    if (!all_rows && &row != &cv.rows.front()) continue;
    os << "  " << std::left << std::setw(30) << row.method << std::right;
    if (std::isfinite(row.median_rotation_deg)) {
      os << row.median_rotation_deg << " deg, " << row.median_translation_mm << " mm";
    } else {
      os << "failed";
    }
    if (row.folds_failed) os << "  (" << row.folds_failed << " fold(s) failed: " << row.note << ")";
    os << "\n";
  }
  const CrossValidationRow& ref = cv.rows.front();
  os << "  per view (" << ref.method << "):\n";
  for (std::size_t k = 0; k < ref.per_view.size(); ++k) {
    os << "    view " << (k < indices.size() ? indices[k] : static_cast<int>(k)) << ": ";
    if (!ref.per_view[k].ok) {
      os << "failed\n";
      continue;
    }
    os << ref.per_view[k].rotation_deg << " deg, " << ref.per_view[k].translation_mm << " mm, " << std::setprecision(2)
       << cv.outlier_score[k] << "x the median" << std::setprecision(4);
    if (std::find(cv.outliers.begin(), cv.outliers.end(), k) != cv.outliers.end()) os << "  <- probable outlier";
    os << "\n";
  }
}


/// `asv handeye`'s options.
struct HandEyeCli {
  PoseInputs in;
  std::string method = "refined", noise_model = "auto", output;
  bool consecutive = false, cross_validate = false, drop_outliers = false;
  double rotation_noise_deg = 0.0, translation_noise_mm = 0.0, outlier_ratio = 4.0;
  int max_partners = 32;
};

void printPose(const std::string& name, const Pose& p) {
  const Eigen::Vector3d tu = p.q.canonical().toRotationVector();
  std::cout << std::fixed << std::setprecision(6) << name << ": t = (" << p.t.x() << ", " << p.t.y() << ", " << p.t.z()
            << ") m, theta-u = (" << tu.x() << ", " << tu.y() << ", " << tu.z() << ") rad\n";
}

/// The solve: views, the noise model chosen, X and F, ViSP's residual, per view, 1 sigma, conditioning.
void printHandEyeResult(const HandEyeResult& r, const std::vector<int>& kept, const HandEyeOptions& o, const HandEyeCli& opt) {
  const std::string x_name = opt.in.eye_to_hand ? "rMc" : "eMc", f_name = opt.in.eye_to_hand ? "eMo" : "rMo";
  std::cout << "views " << kept.size() << ", motion pairs used " << r.pairs_used << ", rejected " << r.pairs_rejected << ", method " << opt.method << "\n";
  if (o.method == HandEyeMethod::Refined) {
    std::cout << "noise model " << toString(r.noise_model_used);
    if (!r.noise_model_reason.empty()) std::cout << " (" << opt.noise_model << ": " << r.noise_model_reason << ")";
    std::cout << "\n";
    for (const HandEyeModelScore& sc : r.model_scores) {
      std::cout << "  held-out " << std::left << std::setw(15) << toString(sc.model) << std::right << std::fixed << std::setprecision(4)
                << sc.rotation_deg << " deg, " << sc.translation_mm << " mm\n";
    }
  }
  printPose(x_name, r.X);
  printPose(f_name, r.F);
  std::cout << std::setprecision(4) << "mean " << f_name << " residual (as ViSP computes it): " << r.residual_rotation_deg << " deg, "
            << r.residual_translation_mm << " mm\n";
  for (std::size_t i = 0; i < r.per_view.size(); ++i) {
    std::cout << "  view " << kept[i] << ": " << r.per_view[i].rotation_deg << " deg, " << r.per_view[i].translation_mm << " mm\n";
  }
  if (r.uncertainty) {
    const HandEyeUncertainty& u = *r.uncertainty;
    const auto sigmas = [](const Eigen::Vector3d& v) {
      std::ostringstream s;
      s << std::setprecision(3) << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
      return s.str();
    };
    std::cout << "1 sigma " << x_name << ": rotation " << sigmas(u.X_rotation_deg) << " deg, translation " << sigmas(u.X_translation_mm)
              << " mm\n1 sigma " << f_name << ": rotation " << sigmas(u.F_rotation_deg) << " deg, translation " << sigmas(u.F_translation_mm)
              << " mm\n";
    for (const std::string& w : u.warnings) std::cout << "warning: " << w << "\n";
  }
  std::cout << "condition numbers: rotation " << r.condition_rotation << ", translation " << r.condition_translation;
  if (r.iterations) std::cout << "; refinement iterations " << r.iterations;
  std::cout << "\n";
}

/// The text output: the solve, the held-out validation (before and after a drop), the verdict.
void printHandEyeText(const HandEyeSession& s, HandEyeSetup setup, const HandEyeCli& opt) {
  HandEyeOptions o;
  o.method = parseHandEyeMethod(opt.method);
  printHandEyeResult(s.result, s.kept, o, opt);
  if (s.validation) {
    printCrossValidation(std::cout, *s.validation, s.given, opt.cross_validate);
    if (opt.drop_outliers) {
      std::cout << (s.dropped.empty() ? "no view dropped" : "dropped views " + list(s.dropped)) << "; the result above is from " << s.rMe.size()
                << " views\n";
      if (s.after_drop) {
        std::cout << "after the drop:\n";
        printCrossValidation(std::cout, *s.after_drop, s.kept, false);
      }
    }
  }
  if (!s.validation_failed.empty()) std::cout << "held-out validation not possible: " << s.validation_failed << "\n";
  if (s.result.uncertainty) {
    const CrossValidation* verdict_cv = s.after_drop ? &*s.after_drop : (s.validation ? &*s.validation : nullptr);
    std::cout << "verdict:\n";
    for (const std::string& line : handEyeVerdict(s.result, setup, s.rMe.size(), verdict_cv, s.kept).lines) std::cout << "  " << line << "\n";
  }
}
/// `asv compare`'s options.
struct CompareCli {
  PoseInputs in;
  int synthetic = 0, repeat = 5;
  double noise_deg = 0.2, noise_mm = 0.5, eMc_angle_deg = 5.0;
  std::uint64_t seed = 1;
  std::string true_eMc, markdown;
  bool cross_validate = false, drop_outliers = false;
  double outlier_ratio = 4.0;
};

/// The views `asv compare` compares on: a synthetic set or ViSP pose files, the truth if known.
struct CompareInput {
  std::vector<Pose> rMe, cMo;
  std::vector<int> indices;
  std::optional<Pose> truth;
  HandEyeSetup setup = HandEyeSetup::EyeInHand;
  std::string source;
};

CompareInput loadCompareInput(const CompareCli& opt, bool json) {
  CompareInput in;
  in.setup = opt.in.eye_to_hand ? HandEyeSetup::EyeToHand : HandEyeSetup::EyeInHand;
  if (opt.synthetic > 0) {
    if (!opt.in.rMe_pattern.empty()) throw InputError("--synthetic and --rMe/--cMo exclude each other");
    SyntheticHandEyeOptions so = defaultSyntheticOptions();
    so.views = opt.synthetic;
    so.rotation_noise_deg = opt.noise_deg;
    so.translation_noise_mm = opt.noise_mm;
    so.seed = opt.seed;
    so.eMc = syntheticEMc(opt.eMc_angle_deg);
    const SyntheticHandEye d = makeSyntheticHandEye(so);
    in.rMe = d.rMe;
    in.cMo = d.cMo;
    in.truth = d.eMc;
    in.setup = HandEyeSetup::EyeInHand;
    std::ostringstream s;
    s << "synthetic: " << opt.synthetic << " views, noise " << opt.noise_deg << " deg / " << opt.noise_mm << " mm, eMc rotation "
      << opt.eMc_angle_deg << " deg, seed " << opt.seed;
    in.source = s.str();
  } else {
    if (opt.in.rMe_pattern.empty() || opt.in.cMo_pattern.empty()) throw InputError("give --rMe and --cMo, or --synthetic N");
    const PosePairs p = loadPairs(opt.in, json);
    in.rMe = p.rMe;
    in.cMo = p.cMo;
    in.indices = p.indices;
    in.source = opt.in.rMe_pattern + " + " + opt.in.cMo_pattern + " (" + std::to_string(p.indices.size()) + " views)";
  }
  if (!opt.true_eMc.empty()) {
    const std::vector<double> v = parseList(opt.true_eMc, "--true-eMc");
    if (v.size() != 6) throw InputError("--true-eMc: expected 6 values tx,ty,tz,tux,tuy,tuz (m, rad)");
    in.truth = Pose(Quaternion::fromRotationVector({v[3], v[4], v[5]}), Eigen::Vector3d(v[0], v[1], v[2]));
  }
  return in;
}

/// The comparison as markdown: each method's eMc, error, residual and time; the held-out table.
std::string compareMarkdown(const CompareInput& in, const std::vector<MethodRun>& runs, const std::optional<CrossValidation>& cv) {
  const std::optional<Pose>& truth = in.truth;
  const std::string& source = in.source;
  const std::vector<int>& indices = in.indices;
  const std::string x_name = in.setup == HandEyeSetup::EyeToHand ? "rMc" : "eMc";
  std::ostringstream md;
  md << "Data: " << source << "\n\n| method | " << x_name << " t (mm) | " << x_name << " theta-u (deg) | "
     << (truth ? "error (deg / mm) | " : "") << "rMo residual (deg / mm) | time per solve (us) |\n|---|---|---|"
     << (truth ? "---|" : "") << "---|---|\n";
  for (const MethodRun& r : runs) {
    md << "| " << r.name << " | ";
    if (!r.ok) {
      md << "failed: " << r.note << " |" << " |" << (truth ? " |" : "") << " | " << std::fixed << std::setprecision(1) << r.time_us << " |\n";
      continue;
    }
    const Eigen::Vector3d tu = r.X.q.canonical().toRotationVector() * kDegPerRad;
    md << std::fixed << std::setprecision(2) << r.X.t.x() * 1e3 << ", " << r.X.t.y() * 1e3 << ", " << r.X.t.z() * 1e3 << " | "
       << std::setprecision(3) << tu.x() << ", " << tu.y() << ", " << tu.z() << " | ";
    if (truth) md << std::setprecision(4) << *r.error_rotation_deg << " / " << *r.error_translation_mm << " | ";
    md << std::setprecision(4) << r.residual_rotation_deg << " / " << r.residual_translation_mm << " | " << std::setprecision(1)
       << r.time_us << " |\n";
  }
  if (cv) {
    md << "\nHeld-out error: each view left out in turn, its target pose cMo predicted from its robot pose by the "
          "solution of the others (median over "
       << cv->outlier_score.size() << " folds).\n\n| method | fixed pose | rotation (deg) | translation (mm) | folds failed |\n|---|---|---|---|---|\n";
    for (const CrossValidationRow& row : cv->rows) {
      md << "| " << row.method << " | " << (row.fixed_pose_estimated ? "estimated" : "averaged") << " | ";
      if (std::isfinite(row.median_rotation_deg)) {
        md << std::fixed << std::setprecision(4) << row.median_rotation_deg << " | " << row.median_translation_mm << " | ";
      } else {
        md << "failed | failed | ";
      }
      md << row.folds_failed << " |\n";
    }
    md << "\nProbable outliers (held-out error of asv refined > " << cv->outlier_ratio << "x its median): ";
    if (cv->outliers.empty()) md << "none";
    for (std::size_t k : cv->outliers) md << (k == cv->outliers.front() ? "" : ", ") << "view " << (k < indices.size() ? indices[k] : static_cast<int>(k));
    md << "\n";
  }
  return md.str();
}

/// The session's options from the command line's (`json`: no text verdict; n views).
HandEyeSessionOptions sessionOptions(const HandEyeCli& o, bool json, std::size_t n) {
  HandEyeSessionOptions so;
  so.solve.method = parseHandEyeMethod(o.method);
  so.solve.noise_model = parseHandEyeNoiseModel(o.noise_model);
  so.solve.all_pairs = !o.consecutive;
  so.solve.max_partners = o.max_partners;
  if ((o.rotation_noise_deg > 0) != (o.translation_noise_mm > 0)) {
    throw InputError("--rotation-noise-deg and --translation-noise-mm go together (both > 0)");
  }
  so.solve.rotation_noise_rad = o.rotation_noise_deg * kRadPerDeg;
  so.solve.translation_noise_m = o.translation_noise_mm * 1e-3;
  so.validation.outlier_ratio = o.outlier_ratio;
  so.validation.peers = o.cross_validate;
  so.validate = o.cross_validate;
  so.drop_outliers = o.drop_outliers;
  // The text output's verdict validates asv's rows too, up to 200 views (N solves would dominate).
  so.validate_if_possible = !json && so.solve.method == HandEyeMethod::Refined && n <= 200 && n >= 4;
  return so;
}

}  // namespace

void addHandEye(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  auto opt = std::make_shared<HandEyeCli>();
  state->app = root.add_subcommand("handeye", "Hand-eye calibration AX = XB (eye-in-hand or eye-to-hand) from ViSP pose files");
  addPoseInputs(state->app, opt->in, true);
  state->app->add_option("--method", opt->method, "paper (eq 14-17) | robust (quaternion null vector) | refined (absolute chain)")
      ->check(CLI::IsMember({"paper", "robust", "refined"}))
      ->capture_default_str();
  state->app->add_option("--noise-model", opt->noise_model,
                         "refined: auto (the model that predicts held-out views best) | lever-arm (maximum likelihood) | isotropic | "
                         "rotation-first (the smallest ViSP rotation residual, then translation) | linear (no refinement)")
      ->check(CLI::IsMember({"auto", "lever-arm", "isotropic", "rotation-first", "linear"}))
      ->capture_default_str();
  state->app->add_option("--rotation-noise-deg", opt->rotation_noise_deg, "refined: known rotation noise (default: estimated)");
  state->app->add_option("--translation-noise-mm", opt->translation_noise_mm, "refined: known translation noise (default: estimated)");
  state->app->add_flag("--consecutive", opt->consecutive, "Use consecutive views only (the paper's motions) instead of all pairs");
  state->app->add_option("--max-partners", opt->max_partners,
                         "Pairs per view beyond 2N+1 views (all pairs below): the linear step's cost is linear in the views")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  state->app->add_flag("--cross-validate", opt->cross_validate,
                       "Leave each view out, predict its target pose: held-out error of every method (asv, ViSP, OpenCV)");
  state->app->add_flag("--drop-outliers", opt->drop_outliers,
                       "Re-solve without the views cross-validation flags (held-out error > --outlier-ratio x the median)");
  state->app->add_option("--outlier-ratio", opt->outlier_ratio, "A view's held-out error over the median that flags it as an outlier")
      ->check(CLI::Range(1.0001, 1e6))
      ->capture_default_str();
  state->app->add_option("--output", opt->output, "Write the result (eMc, or rMc with --eye-to-hand) as ViSP pose YAML");
  state->app->add_flag("--json", state->json, "Print one JSON object");
  state->run = [state, opt]() {
    const PosePairs pairs = loadPairs(opt->in, state->json);
    const HandEyeSessionOptions so = sessionOptions(*opt, state->json, pairs.rMe.size());
    const HandEyeSetup setup = opt->in.eye_to_hand ? HandEyeSetup::EyeToHand : HandEyeSetup::EyeInHand;
    const HandEyeSession s = runHandEyeSession(pairs.rMe, pairs.cMo, pairs.indices, setup, so);
    const std::string x_name = opt->in.eye_to_hand ? "rMc" : "eMc";
    if (!opt->output.empty()) writeVispPoseYaml(opt->output, s.result.X, x_name + " estimated by asv handeye --method " + opt->method);
    if (state->json) {
      nlohmann::json j = json::handEye(s.result, setup, so.solve.method, {s.kept, pairs.only_first, pairs.only_second});
      if (s.validation) {
        j["cross_validation"] = json::crossValidation(*s.validation, s.given);
        if (opt->drop_outliers) j["dropped_views"] = s.dropped;
        if (s.after_drop) j["cross_validation_after_drop"] = json::crossValidation(*s.after_drop, s.kept);
      }
      printJson(j);
      return 0;
    }
    printHandEyeText(s, setup, *opt);
    if (!opt->output.empty()) std::cout << "wrote " << opt->output << "\n";
    return 0;
  };
  out.push_back(std::move(cmd));
}

void addCompare(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  auto opt = std::make_shared<CompareCli>();
  state->app = root.add_subcommand("compare", "Every hand-eye solver (asv, ViSP, OpenCV) on the same data, one table");
  addPoseInputs(state->app, opt->in, false);
  state->app->add_option("--synthetic", opt->synthetic, "Instead of files: N synthetic views (hemisphere 0.4-0.6 m)");
  state->app->add_option("--noise-deg", opt->noise_deg, "Synthetic: rotation noise sigma per axis")->capture_default_str();
  state->app->add_option("--noise-mm", opt->noise_mm, "Synthetic: translation noise sigma per axis")->capture_default_str();
  state->app->add_option("--seed", opt->seed, "Synthetic: random seed")->capture_default_str();
  state->app->add_option("--eMc-angle-deg", opt->eMc_angle_deg, "Synthetic: rotation angle of the true eMc")->capture_default_str();
  state->app->add_option("--true-eMc", opt->true_eMc, "True eMc as tx,ty,tz,tux,tuy,tuz (m, rad) for the error column");
  state->app->add_option("--repeat", opt->repeat, "Solves per method for the timing (median)")->capture_default_str();
  state->app->add_option("--markdown", opt->markdown, "Also write the table to this file");
  state->app->add_flag("--cross-validate", opt->cross_validate,
                       "Also the held-out error of every method on the same leave-one-out folds, and the outlier views");
  state->app->add_flag("--drop-outliers", opt->drop_outliers,
                       "Compare the methods without the views cross-validation flags (implies --cross-validate)");
  state->app->add_option("--outlier-ratio", opt->outlier_ratio, "A view's held-out error over the median that flags it as an outlier")
      ->check(CLI::Range(1.0001, 1e6))
      ->capture_default_str();
  state->app->add_flag("--json", state->json, "Print one JSON object");
  state->run = [state, opt]() {
    CompareInput in = loadCompareInput(*opt, state->json);
    std::optional<CrossValidation> cv;
    std::vector<int> dropped;  // file indices (positions for synthetic data)
    if (opt->cross_validate || opt->drop_outliers) {
      CrossValidationOptions co;
      co.outlier_ratio = opt->outlier_ratio;
      cv = crossValidateHandEye(in.rMe, in.cMo, in.setup, co);
      if (opt->drop_outliers && !cv->outliers.empty()) {
        for (std::size_t k : cv->outliers) dropped.push_back(k < in.indices.size() ? in.indices[k] : static_cast<int>(k));
        in.rMe = withoutViews(in.rMe, cv->outliers);
        in.cMo = withoutViews(in.cMo, cv->outliers);
        in.source += ", without view(s) " + list(dropped) + " (probable outliers)";
      }
    }
    const std::vector<MethodRun> runs = compareHandEye(in.rMe, in.cMo, in.setup, opt->repeat, in.truth);
    if (state->json) {
      nlohmann::json rows = nlohmann::json::array();
      for (const MethodRun& r : runs) rows.push_back(json::methodRun(r, in.setup));
      nlohmann::json j{{"source", in.source}, {"methods", rows}};
      if (cv) j["cross_validation"] = json::crossValidation(*cv, in.indices);
      if (opt->drop_outliers) j["dropped_views"] = dropped;
      printJson(j);
    }
    const std::string md = compareMarkdown(in, runs, cv);
    if (!state->json) std::cout << md;
    if (!opt->markdown.empty()) {
      std::ofstream f(opt->markdown);
      if (!(f << md)) throw InputError(opt->markdown + ": cannot write");
    }
    return 0;
  };
  out.push_back(std::move(cmd));
}

}  // namespace asv::app
