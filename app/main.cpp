// SPDX-License-Identifier: GPL-2.0-or-later
// `asv`: the command-line front end. Each subcommand parses options, calls libasv, prints results.
// Exit codes (docs/architecture.md): 0 ok, 2 bad input, 3 degenerate problem, 1 anything else.
#include <malloc.h>

#include <iostream>

#include "common.h"
#include "geometry/error.h"

namespace {
/// The one writer of errors: never throws, whatever bytes of the input the message quotes.
int reportError(bool json, const std::string& kind, const std::string& message, int code) noexcept {
  try {
    const std::string text = asv::app::printableText(message);
    if (json) {
      asv::app::printJson({{"error", text}, {"kind", kind}});
    } else {
      std::cerr << "asv: error: " << text << std::endl;
    }
  } catch (...) {
    // Out of memory or a closed stream: nothing left to say it with; the exit code still tells.
  }
  return code;
}

bool wantsJson(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--json") return true;
  }
  return false;
}

/// The command's exit code: 2 for bad input, 3 for a degenerate problem, 1 for anything else thrown.
int runCommand(const asv::app::Subcommand& cmd) {
  try {
    return cmd.run();
  } catch (const asv::InputError& e) {
    return reportError(cmd.json, "input", e.what(), 2);
  } catch (const asv::DegenerateError& e) {
    return reportError(cmd.json, "degenerate", e.what(), 3);
  } catch (const std::exception& e) {
    return reportError(cmd.json, "internal", e.what(), 1);
  }
}
}  // namespace

int main(int argc, char** argv) {
  // Each camera frame allocates and frees megabyte buffers (renders, the AprilTag detector's
  // copies); with glibc's defaults they are mmap'd and returned every time, and the page faults
  // cost two thirds of a servo step on this machine (33 -> 91 steps/s with these two settings).
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  CLI::App root{"asv — Active Stereo Vision: hand-eye stereo calibration, reconstruction and servoing", "asv"};
  root.set_version_flag("--version", std::string("asv ") + ASV_VERSION);
  root.require_subcommand(1);
  std::vector<std::unique_ptr<asv::app::Subcommand>> commands;
  asv::app::addFk(root, commands);
  asv::app::addReconstruct(root, commands);
  asv::app::addStereoCalibrate(root, commands);
  asv::app::addPaper(root, commands);
  asv::app::addHandEye(root, commands);
  asv::app::addCompare(root, commands);
  asv::app::addPoses(root, commands);
  asv::app::addTrack(root, commands);
  asv::app::addCalibrateSim(root, commands);
  asv::app::addCameraJoints(root, commands);
  asv::app::addSim(root, commands);
  asv::app::addSimCompare(root, commands);
  asv::app::addNode(root, commands);
  asv::app::addLaunch(root, commands);
  asv::app::addEcho(root, commands);

  // A first word that names no command is named back, with the nearest command's name.
  if (argc > 1 && argv[1][0] != '-' && root.get_subcommands([&](CLI::App* c) { return c->get_name() == argv[1]; }).empty()) {
    std::vector<std::string> names;
    for (const CLI::App* c : root.get_subcommands({})) names.push_back(c->get_name());
    const std::string near = asv::app::nearestName(argv[1], names);
    return reportError(wantsJson(argc, argv), "input", std::string("unknown command '") + argv[1] + "'" + (near.empty() ? "" : "; did you mean '" + near + "'?") +
                                          " (asv --help lists the commands)", 2);
  }
  try {
    root.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return root.exit(e);
  } catch (const CLI::ParseError& e) {
    return reportError(wantsJson(argc, argv), "input", e.what(), 2);
  }

  for (const auto& cmd : commands) {
    if (cmd->app->parsed() && cmd->run) return runCommand(*cmd);
  }
  return reportError(false, "input", "no subcommand given (see asv --help)", 2);
}
