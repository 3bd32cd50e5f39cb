# SPDX-License-Identifier: GPL-2.0-or-later
# Type stub of the asv module (asv._asv), for editors and type checkers.
from typing import Any, Iterator, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]

POINT_STATUS: Tuple[str, ...]  # status codes of StereoRig.reconstruct: ok, near_singular, rays_parallel, behind_camera, outside_distortion, invalid_input

class InputError(ValueError): ...
class DegenerateError(ValueError): ...

def read_pose_pairs(rMe_pattern: str, cMo_pattern: str) -> Tuple[Array, Array, list[int]]:
    """ViSP pose YAML files paired by index -> (rMe (N, 4, 4), cMo (N, 4, 4), indices)."""

class HandEyeResult:
    @property
    def eMc(self) -> Array: """(4, 4), eye-in-hand: the camera in the hand (m)."""
    @property
    def rMo(self) -> Array: """(4, 4), eye-in-hand: the target in the robot base (m)."""
    @property
    def rMc(self) -> Array: """(4, 4), eye-to-hand: the camera in the robot base (m)."""
    @property
    def eMo(self) -> Array: """(4, 4), eye-to-hand: the target in the hand (m)."""
    residual_rotation_deg: float
    residual_translation_mm: float
    pairs_used: int
    pairs_rejected: int
    noise: dict[str, float]
    per_view: dict[str, Array]
    uncertainty: Optional[dict[str, Any]]
    noise_model: Optional[dict[str, Any]]
    def to_dict(self) -> dict[str, Any]: """The object `asv handeye --json` prints."""

def hand_eye(rMe: Array, cMo: Array, method: str = "refined", eye_to_hand: bool = False, noise_model: str = "auto",
             indices: Optional[Sequence[int]] = None) -> HandEyeResult:
    """Hand-eye calibration AX = XB from (N, 4, 4) rMe and cMo (method: paper | robust | refined)."""

def cross_validate_hand_eye(rMe: Array, cMo: Array, eye_to_hand: bool = False, peers: bool = True, outlier_ratio: float = 4.0,
                            noise_model: str = "auto", indices: Optional[Sequence[int]] = None) -> dict[str, Any]:
    """Leave-one-out held-out error of every method and the outlier views, as `asv handeye --cross-validate --json`."""

def hand_eye_verdict(rMe: Array, cMo: Array, eye_to_hand: bool = False,
                     indices: Optional[Sequence[int]] = None) -> dict[str, Any]:
    """The verdict `asv handeye` prints: precise, add_views, weakest_direction, rotate_about, lines."""

def compare(rMe: Array, cMo: Array, true_eMc: Optional[Array] = None, eye_to_hand: bool = False,
            repeat: int = 5) -> list[dict[str, Any]]:
    """asv's three methods, ViSP and OpenCV's seven on the same data, as `asv compare --json`."""

class StereoRig:
    @staticmethod
    def load(path: str) -> "StereoRig": """Reads a rig YAML (camera1, camera2, c2Mc1)."""
    @property
    def c2Mc1(self) -> Array: """(4, 4): camera-1 coordinates into camera 2 (m)."""
    def reconstruct(self, pixels: Array, method: str = "auto", threads: int = 1
                    ) -> Tuple[Array, npt.NDArray[np.uint8], Array]:
        """(N, 4) pixel pairs (u1, v1, u2, v2) -> (points (N, 3) in camera 1, status (N,), conditioning (N,))."""

class Robot:
    @staticmethod
    def load(path: str) -> "Robot": """Reads a robot YAML (screw axes, limits, tool frame)."""
    @property
    def dof(self) -> int: ...
    def fk(self, q: Array) -> Array: """rMe: q (dof,) -> (4, 4), q (N, dof) -> (N, 4, 4); radians."""
    def jacobian(self, q: Array, frame: str = "base") -> Array: """(6, dof) or (N, 6, dof): rows (v, omega)."""

class LcmLogReader(Iterator[Tuple[int, str, dict[str, Any]]]):
    def __iter__(self) -> "LcmLogReader": ...
    def __next__(self) -> Tuple[int, str, dict[str, Any]]: ...

def read_lcm_log(path: str, channels: str = ".*") -> LcmLogReader:
    """(utime, channel, message dict) for each event of an LCM log whose channel matches `channels`."""

def stereo_calibrate(left: str, right: str, target: str, model: str = "brown_conrady", corners: str = "sb",
                     no_k3: bool = False, cross_validate: bool = False) -> dict[str, Any]:
    """A stereo pair calibrated from its image pairs, as `asv stereo-calibrate --json`."""

def track(source: str, camera: Optional[str] = None, target: str = "", ahead: int = 3, source2: Optional[str] = None,
          rig: Optional[str] = None, max_skew_ms: float = 10.0) -> dict[str, Any]:
    """A target followed through real frames, as `asv track --json`: {'frames': [...], 'summary': {...}}."""
