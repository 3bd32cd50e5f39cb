// SPDX-License-Identifier: GPL-2.0-or-later
// ViSP prints to stdout from some library calls (vpXmlParserCamera::parse, vpHandEyeCalibration).
// asv's library never prints, and `--json` promises one JSON object on stdout, so such calls run
// inside a QuietStdout scope: file descriptor 1 goes to /dev/null until the scope ends.
#pragma once

namespace asv::io {

class QuietStdout {
 public:
  QuietStdout();
  ~QuietStdout();
  QuietStdout(const QuietStdout&) = delete;
  QuietStdout& operator=(const QuietStdout&) = delete;

 private:
  int saved_fd_ = -1;
};

}  // namespace asv::io
