# SPDX-License-Identifier: GPL-2.0-or-later
"""asv: Active Stereo Vision with hand-eye calibration (Kim, Lee, Shin 2004), from Python.

The same library as the `asv` command, on numpy arrays. Poses are (4, 4) float64 homogeneous
matrices named by ViSP's monogram: aMb maps coordinates of frame b into frame a (rMe: the hand in
the robot base; cMo: the target in the camera; eMc: the camera in the hand). Units are metres and
radians unless a name ends in _mm or _deg. See docs/python.md.
"""
from ._asv import (
    POINT_STATUS,
    DegenerateError,
    HandEyeResult,
    InputError,
    LcmLogReader,
    Robot,
    StereoRig,
    compare,
    cross_validate_hand_eye,
    hand_eye,
    hand_eye_verdict,
    read_lcm_log,
    read_pose_pairs,
    stereo_calibrate,
    track,
)

__all__ = [
    "POINT_STATUS", "DegenerateError", "HandEyeResult", "InputError", "LcmLogReader", "Robot", "StereoRig",
    "compare", "cross_validate_hand_eye", "hand_eye", "hand_eye_verdict", "read_lcm_log", "read_pose_pairs", "stereo_calibrate",
    "track",
]
