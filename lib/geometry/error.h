// SPDX-License-Identifier: GPL-2.0-or-later
// asv's exception types. Library code never prints; it throws one of these with a message a user
// can act on (which file, field or value; what was expected).
#pragma once

#include <stdexcept>
#include <string>

namespace asv {

/// Base of every asv exception.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad user input: a missing or malformed file, a field out of range, NaN, wrong units.
class InputError : public Error {
 public:
  using Error::Error;
};

/// Well-formed input describing an unsolvable problem: parallel motion axes, a point on the
/// stereo singular plane, a target parallel to the image plane.
class DegenerateError : public Error {
 public:
  using Error::Error;
};

}  // namespace asv
