# SPDX-License-Identifier: GPL-2.0-or-later
# The Python module against the CLI on the same data, ViSP's published figures, ground truth,
# and bad input. Run by ctest: python3 -m pytest tests/python (PYTHONPATH=build/python, ASV_EXE,
# ASV_SOURCE_DIR set by tests/CMakeLists.txt).
import json
import math
import os
import pathlib
import struct
import subprocess

import numpy as np
import pytest

import asv

SRC = pathlib.Path(os.environ.get("ASV_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
EXE = os.environ.get("ASV_EXE", str(SRC / "build" / "bin" / "asv"))
PANDA = SRC / "data" / "visp" / "visp-3.5-panda-poses"
RMe_PATTERN, CMo_PATTERN = str(PANDA / "pose_fPe_%d.yaml"), str(PANDA / "pose_cPo_%d.yaml")


def cli(*args):
    r = subprocess.run([EXE, *args, "--json"], capture_output=True, text=True, env={**os.environ, "LCM_DEFAULT_URL": "memq://"})
    assert r.returncode == 0, r.stdout + r.stderr
    return json.loads(r.stdout)


def assert_same(a, b, path="", rel=1e-12):
    """Equal structure and non-float values; floats within `rel` (relative, with an absolute floor)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), f"{path}: keys {sorted(a)} vs {sorted(b)}"
        for k in a:
            assert_same(a[k], b[k], f"{path}.{k}", rel)
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), f"{path}: lengths"
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{path}[{i}]", rel)
    elif isinstance(a, float) or isinstance(b, float):
        if path.startswith(".noise_model.scores"):
            # auto's held-out scores include rotation-first fits on 7 views, whose 1e8 weight
            # ratio turns the inputs' one-ulp difference into about 1e-5 relative.
            rel = max(rel, 1e-4)
        assert math.isclose(a, b, rel_tol=rel, abs_tol=rel), f"{path}: {a} vs {b}"
    else:
        assert a == b, f"{path}: {a!r} vs {b!r}"


@pytest.fixture(scope="module")
def panda():
    return asv.read_pose_pairs(RMe_PATTERN, CMo_PATTERN)


# ---- hand-eye ---------------------------------------------------------------------------------

def test_read_pose_pairs_shapes_and_indices(panda):
    rMe, cMo, indices = panda
    assert rMe.shape == (8, 4, 4) and cMo.shape == (8, 4, 4) and rMe.dtype == np.float64
    assert indices == list(range(1, 9))
    np.testing.assert_allclose(rMe[:, 3, :], np.tile([0, 0, 0, 1.0], (8, 1)))
    for R in rMe[:, :3, :3]:
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    # pose_fPe_1.yaml: t = (0.400422, -0.0262847, 0.365594)
    np.testing.assert_allclose(rMe[0, :3, 3], [0.400422, -0.0262847, 0.365594], atol=1e-12)


@pytest.mark.parametrize("method,noise_model", [("refined", "auto"), ("robust", "auto"), ("paper", "auto"), ("refined", "rotation-first")])
def test_hand_eye_to_dict_is_the_cli_json(panda, method, noise_model):
    rMe, cMo, indices = panda
    r = asv.hand_eye(rMe, cMo, method=method, noise_model=noise_model, indices=indices)
    ours = r.to_dict()
    theirs = cli("handeye", "--rMe", RMe_PATTERN, "--cMo", CMo_PATTERN, "--method", method, "--noise-model", noise_model)
    # The arrays carry 4x4 matrices: the quaternion comes back from the rotation matrix, about one
    # ulp away from the YAML's theta-u conversion, so floats agree to 1e-12, not bit for bit.
    assert_same(ours, theirs)
    np.testing.assert_allclose(r.eMc[:3, 3], theirs["eMc"]["translation_m"], atol=1e-14)
    assert r.residual_rotation_deg == ours["residual"]["rotation_deg"]
    assert r.pairs_used == theirs["pairs_used"] and r.pairs_rejected == theirs["pairs_rejected"]
    assert r.per_view["rotation_deg"].shape == (8,)


def test_hand_eye_against_visps_published_panda_result(panda):
    rMe, cMo, _ = panda
    r = asv.hand_eye(rMe, cMo)
    # ViSP 3.5's tutorial: eMc t = (0.05346, -0.00952, -0.04510) m; asv's refined result lies within 2.5 mm of it.
    assert np.linalg.norm(r.eMc[:3, 3] - [0.05346, -0.00952, -0.04510]) < 2.5e-3
    # And its translation residual is below ViSP's own (2.762 mm on these files).
    assert r.residual_translation_mm < 2.762
    with pytest.raises(AttributeError):
        r.rMc  # an eye-in-hand result has no rMc


def test_compare_has_every_method_with_the_cli_fields(panda):
    rMe, cMo, _ = panda
    rows = asv.compare(rMe, cMo, repeat=1)
    theirs = cli("compare", "--rMe", RMe_PATTERN, "--cMo", CMo_PATTERN, "--repeat", "1")["methods"]
    assert [r["method"] for r in rows] == [r["method"] for r in theirs]
    assert len(rows) == 11
    for a, b in zip(rows, theirs):
        assert set(a) == set(b)
        if a["ok"]:
            np.testing.assert_allclose(a["eMc"]["translation_m"], b["eMc"]["translation_m"], atol=1e-9)
    visp = next(r for r in rows if r["method"] == "ViSP calibrate")
    # ViSP's mean residual on the Panda recording: 0.4185 deg, 2.762 mm (data/visp/README.md).
    assert visp["residual"]["rotation_deg"] == pytest.approx(0.4185, abs=5e-4)
    assert visp["residual"]["translation_mm"] == pytest.approx(2.762, abs=5e-3)
    truth = asv.hand_eye(rMe, cMo).eMc
    with_truth = asv.compare(rMe, cMo, true_eMc=truth, repeat=1)
    assert all("error" in r for r in with_truth if r["ok"])


def test_cross_validation_and_verdict_are_the_clis(panda):
    rMe, cMo, indices = panda
    ours = asv.cross_validate_hand_eye(rMe, cMo, indices=indices)
    theirs = cli("handeye", "--rMe", RMe_PATTERN, "--cMo", CMo_PATTERN, "--cross-validate")["cross_validation"]
    assert [r["method"] for r in ours["rows"]] == [r["method"] for r in theirs["rows"]]
    assert len(ours["rows"]) == 12 and ours["outliers"] == theirs["outliers"] == []
    for a, b in zip(ours["rows"], theirs["rows"]):
        assert a["median"]["rotation_deg"] == pytest.approx(b["median"]["rotation_deg"], rel=1e-6)
    # Issue 20's table: asv refined 0.4624 deg on the Panda recording's held-out views.
    assert ours["rows"][0]["median"]["rotation_deg"] == pytest.approx(0.4624, abs=1e-3)
    # A view corrupted on purpose (3 deg, 20 mm) is the one flagged.
    bad = cMo.copy()
    c, s = math.cos(math.radians(3)), math.sin(math.radians(3))
    bad[4] = np.array([[1, 0, 0, 0.0115], [0, c, -s, -0.0115], [0, s, c, 0.0115], [0, 0, 0, 1]]) @ bad[4]
    flagged = asv.cross_validate_hand_eye(rMe, bad, peers=False, indices=indices)
    assert flagged["outliers"] == [indices[4]]
    v = asv.hand_eye_verdict(rMe, bad, indices=indices)
    assert v["add_views"] and any(f"Probable outlier: {indices[4]}" in line for line in v["lines"])
    assert asv.hand_eye(rMe, cMo).noise_model["used"] == "lever-arm"
    with pytest.raises(asv.InputError):
        asv.cross_validate_hand_eye(rMe[:3], cMo[:3])


def test_bad_pose_arrays_name_the_argument_and_index(panda):
    rMe, cMo, _ = panda
    assert issubclass(asv.InputError, ValueError) and issubclass(asv.DegenerateError, ValueError)
    with pytest.raises(asv.InputError, match=r"rMe: expected shape \(N, 4, 4\)"):
        asv.hand_eye(rMe[:, :3, :], cMo)
    with pytest.raises(asv.InputError, match="rMe: expected dtype float64"):
        asv.hand_eye(rMe.astype(np.float32), cMo)
    with pytest.raises(asv.InputError, match="cMo: expected a numpy array"):
        asv.hand_eye(rMe, cMo.tolist())
    nan = cMo.copy()
    nan[5, 1, 3] = np.nan
    with pytest.raises(asv.InputError, match=r"cMo\[5\]: a value is NaN"):
        asv.hand_eye(rMe, nan)
    skew = rMe.copy()
    skew[2, :3, :3] *= 1.01
    with pytest.raises(asv.InputError, match=r"rMe\[2\]"):
        asv.hand_eye(skew, cMo)
    with pytest.raises(asv.InputError, match="paired by index"):
        asv.hand_eye(rMe, cMo[:7])
    with pytest.raises(asv.DegenerateError, match="at least 3 views"):
        asv.hand_eye(rMe[:2], cMo[:2])
    with pytest.raises(asv.DegenerateError, match="informative motion"):
        asv.hand_eye(np.repeat(rMe[:1], 5, axis=0), np.repeat(cMo[:1], 5, axis=0))
    with pytest.raises(asv.InputError):
        asv.hand_eye(rMe, cMo, method="best")
    with pytest.raises(asv.InputError, match="pose_fPe"):
        asv.read_pose_pairs(str(SRC / "nowhere" / "pose_fPe_%d.yaml"), CMo_PATTERN)


# ---- kinematics -------------------------------------------------------------------------------

def test_robot_fk_matches_the_cli_and_the_jacobian_its_derivative():
    robot = asv.Robot.load(str(SRC / "config" / "robots" / "staubli_6r.yaml"))
    q_deg = np.array([10, 20, 30, 40, 50, 60.0])
    T = robot.fk(np.radians(q_deg))
    theirs = cli("fk", "--joints-deg", ",".join(str(v) for v in q_deg))["rMe"]
    np.testing.assert_allclose(T[:3, 3], theirs["translation_m"], atol=1e-12)
    # docs/math.md §1: the zero pose puts the tool at (0, 625, 625) mm.
    np.testing.assert_allclose(robot.fk(np.zeros(6))[:3, 3], [0, 0.625, 0.625], atol=1e-12)
    qs = np.radians(np.array([[0, 0, 0, 0, 0, 0], q_deg, -q_deg / 2]))
    stacked = robot.fk(qs)
    assert stacked.shape == (3, 4, 4)
    for k in range(3):
        np.testing.assert_array_equal(stacked[k], robot.fk(qs[k]))
    # The base Jacobian's linear rows are d(tool origin)/dq: central differences agree.
    q = np.radians(q_deg)
    J = robot.jacobian(q)
    assert J.shape == (6, 6) and robot.jacobian(qs).shape == (3, 6, 6)
    h = 1e-6
    for j in range(6):
        dq = np.zeros(6)
        dq[j] = h
        d = (robot.fk(q + dq)[:3, 3] - robot.fk(q - dq)[:3, 3]) / (2 * h)
        np.testing.assert_allclose(J[:3, j], d, atol=1e-8)
    with pytest.raises(asv.InputError, match="5 joint values for the 6-joint robot"):
        robot.fk(np.zeros(5))
    with pytest.raises(asv.InputError, match=r"q\[1, 3\]: not a finite number"):
        robot.fk(np.array([np.zeros(6), [0, 0, 0, np.inf, 0, 0]]))
    with pytest.raises(asv.InputError, match="frame"):
        robot.jacobian(q, frame="world")


# ---- stereo -----------------------------------------------------------------------------------

def camera(path):
    c = {}
    for line in pathlib.Path(path).read_text().splitlines():
        line = line.split("#")[0].strip()
        if ":" in line:
            k, v = line.split(":", 1)
            c[k.strip()] = float(v)
    return c


def project(c, P):
    """The paper's model (docs/math.md §2): pinhole, then s = 2 / (1 + sqrt(1 + 4 k rho^2))."""
    fx, fy = c["fx_px"], c["mu"] * c["fx_px"]
    xu, yu = fx * P[:, 0] / P[:, 2], fy * P[:, 1] / P[:, 2]
    rho2 = c["mu"] ** 2 * xu ** 2 + yu ** 2
    s = 2 / (1 + np.sqrt(1 + 4 * c["k_px2"] * rho2))
    return np.stack([c["u0_px"] + s * xu, c["v0_px"] + s * yu], axis=1)


@pytest.fixture(scope="module")
def rig_file(tmp_path_factory):
    d = tmp_path_factory.mktemp("rig")
    f = d / "rig.yaml"
    cams = SRC / "config" / "cameras"
    f.write_text(f"camera1: {cams / 'paper_c1.yaml'}\ncamera2: {cams / 'paper_c2.yaml'}\n"
                 "c2Mc1: {translation_m: [-0.12, 0.01, 0.004], euler_xyz_deg: [1.0, -8.0, 0.5]}\n")
    return f


def rotation_xyz(deg):
    a, b, g = np.radians(deg)
    Rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    Ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
    Rz = np.array([[math.cos(g), -math.sin(g), 0], [math.sin(g), math.cos(g), 0], [0, 0, 1]])
    return Rz @ Ry @ Rx  # fixed-axis XYZ (docs/math.md §0)


def test_reconstruct_recovers_points_projected_with_the_papers_model(rig_file):
    rig = asv.StereoRig.load(str(rig_file))
    R, t = rotation_xyz([1.0, -8.0, 0.5]), np.array([-0.12, 0.01, 0.004])
    np.testing.assert_allclose(rig.c2Mc1[:3, :3], R, atol=1e-12)
    rng = np.random.default_rng(7)
    P = np.column_stack([rng.uniform(-0.15, 0.15, 500), rng.uniform(-0.15, 0.15, 500), rng.uniform(0.3, 0.55, 500)])
    c1, c2 = camera(SRC / "config/cameras/paper_c1.yaml"), camera(SRC / "config/cameras/paper_c2.yaml")
    pixels = np.hstack([project(c1, P), project(c2, P @ R.T + t)])
    for method in ("lsq", "optimal", "auto"):
        points, status, conditioning = rig.reconstruct(pixels, method=method)
        assert points.shape == (500, 3) and status.dtype == np.uint8 and conditioning.shape == (500,)
        ok = status == asv.POINT_STATUS.index("ok")
        assert ok.mean() > 0.9
        np.testing.assert_allclose(points[ok], P[ok], atol=1e-9)
        assert np.all((conditioning >= 0) & (conditioning <= 1))
    # The input is read in place whatever its layout: a Fortran-ordered copy and a strided view give the same.
    ref = rig.reconstruct(pixels)[0]
    np.testing.assert_array_equal(rig.reconstruct(np.asfortranarray(pixels))[0], ref)
    wide = np.zeros((500, 8))
    wide[:, ::2] = pixels
    np.testing.assert_array_equal(rig.reconstruct(wide[:, ::2])[0], ref)
    np.testing.assert_array_equal(rig.reconstruct(pixels, threads=2)[0], ref)
    big = np.tile(pixels, (20, 1))
    np.testing.assert_array_equal(rig.reconstruct(big, threads=2)[0], np.tile(ref, (20, 1)))
    # A point behind both cameras (its mirror image through camera 1's centre) is flagged.
    Pb = -P[:1]
    behind = np.hstack([project(c1, Pb), project(c2, Pb @ R.T + t)])
    _, st, _ = rig.reconstruct(np.vstack([behind, pixels[:1]]))
    assert asv.POINT_STATUS[st[0]] == "behind_camera"
    assert asv.POINT_STATUS[st[1]] == "ok"


def test_reconstruct_refuses_bad_pixels(rig_file):
    rig = asv.StereoRig.load(str(rig_file))
    with pytest.raises(asv.InputError, match=r"pixels: expected shape \(N, 4\)"):
        rig.reconstruct(np.zeros((3, 3)))
    with pytest.raises(asv.InputError, match="dtype float64"):
        rig.reconstruct(np.zeros((3, 4), dtype=np.int64))
    bad = np.full((3, 4), 600.0)
    bad[2, 1] = np.nan
    with pytest.raises(asv.InputError, match=r"pixels\[2, 1\]: not a finite number"):
        rig.reconstruct(bad)
    with pytest.raises(asv.InputError, match="threads"):
        rig.reconstruct(np.full((3, 4), 600.0), threads=3)
    with pytest.raises(asv.InputError):
        asv.StereoRig.load(str(SRC / "nowhere.yaml"))
    with pytest.raises(asv.DegenerateError):
        asv.StereoRig.load(str(SRC / "tests" / "integration" / "zero_baseline_rig.yaml"))


# ---- LCM logs ---------------------------------------------------------------------------------

def log_event(eventnum, utime, channel, data):
    ch = channel.encode()
    return struct.pack(">IqqII", 0xEDA1DA01, eventnum, utime, len(ch), len(data)) + ch + data


def test_read_lcm_log_of_a_sim_run_and_a_malformed_message(tmp_path):
    log = tmp_path / "sim.lcmlog"
    summary = cli("sim", "--config", str(SRC / "config" / "scenario" / "default.yaml"), "--out", str(tmp_path / "out"),
                  "--lcm-url", f"file://{log}?mode=w")
    events = list(asv.read_lcm_log(str(log)))
    by_channel = {}
    for utime, channel, m in events:
        assert isinstance(utime, int) and "error" not in m
        by_channel.setdefault(channel, []).append(m)
    assert {len(v) for v in by_channel.values()} == {summary["iterations"]}
    poses = list(asv.read_lcm_log(str(log), channels="ASV_TARGET_POSE"))
    assert len(poses) == summary["iterations"] and all(m["type"] == "pose_t" for _, _, m in poses)
    q = np.array([m["position_rad"] for m in by_channel["ASV_JOINT_STATE"]])
    assert q.shape == (summary["iterations"], 6) and np.all(np.isfinite(q))
    last = by_channel["ASV_SERVO_STATUS"][-1]
    assert last["converged"] == 1 and last["translation_error_m"] * 1e3 == pytest.approx(summary["final_estimated_error"]["translation_mm"])
    # A forged joint_state_t (its type hash, a hostile count) between two good events: reported, and the iteration goes on.
    raw = log.read_bytes()
    first = raw[:raw.index(struct.pack(">I", 0xEDA1DA01), 4)]  # the first event, as written
    joint_hash = struct.unpack(">q", first[28 + len("ASV_JOINT_STATE"):36 + len("ASV_JOINT_STATE")])[0]
    forged = struct.pack(">qqq", joint_hash, 0, 0) + struct.pack(">i", 0x7F000006)
    bad = tmp_path / "bad.lcmlog"
    bad.write_bytes(first + log_event(1, 5, "ASV_JOINT_STATE", forged) + log_event(2, 6, "ASV_OTHER", b"xyz") + first)
    out = list(asv.read_lcm_log(str(bad)))
    assert len(out) == 4
    assert "error" in out[1][2] and out[1][2]["type"] == "joint_state_t"
    assert out[2][2]["type"] == "unknown"
    assert out[3][2] == out[0][2]
    with pytest.raises(asv.InputError, match="no such LCM log"):
        asv.read_lcm_log(str(tmp_path / "missing.lcmlog"))
    with pytest.raises(asv.InputError, match="regular expression"):
        asv.read_lcm_log(str(log), channels="(")


# ---- docs ---------------------------------------------------------------------------------------

def test_the_worked_example_of_docs_python_runs(tmp_path, monkeypatch, capsys):
    import re
    text = (SRC / "docs" / "python.md").read_text(encoding="utf-8")
    blocks = re.findall(r"^```python\n(.*?)^```", text, flags=re.M | re.S)
    assert len(blocks) == 1
    # A clone's layout after scripts/main.sh: build/bin/asv, config/, data/; out/ is written here.
    (tmp_path / "build" / "bin").mkdir(parents=True)
    (tmp_path / "build" / "bin" / "asv").symlink_to(pathlib.Path(EXE).resolve())
    (tmp_path / "config").symlink_to(SRC / "config")
    (tmp_path / "data").symlink_to(SRC / "data")
    (tmp_path / "out").mkdir()
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("LCM_DEFAULT_URL", "memq://")
    exec(compile(blocks[0], "docs/python.md", "exec"), {})
    printed = capsys.readouterr().out
    assert "ViSP calibrate" in printed and "steps; joint 1 moved" in printed


OPENCV_SAMPLES = pathlib.Path("/usr/share/doc/opencv-doc/examples/data")


def test_stereo_calibrate_on_bouguets_pairs():
    """asv.stereo_calibrate gives the CLI's dict: Bouguet's baseline (99.80 mm) within 0.5%, and a
    joint RMS no larger than cv::stereoCalibrate's on the same corners."""
    r = asv.stereo_calibrate(str(OPENCV_SAMPLES / "left%02d.jpg"), str(OPENCV_SAMPLES / "right%02d.jpg"), "chessboard:9x6:0.030")
    assert abs(r["baseline_mm"] - 99.80) < 0.5
    assert r["pairs_used"] == 13
    assert [s["index"] for s in r["pairs_skipped"]] == [10]
    assert r["joint_rms_px"] <= r["opencv"]["reprojection_rms_px"] + 1e-9
    assert r["camera1"]["distortion"]["model"] == "brown_conrady"
    assert r["uncertainty"]["baseline_mm"] > 0
    with pytest.raises(asv.InputError):
        asv.stereo_calibrate(str(OPENCV_SAMPLES / "none%02d.jpg"), str(OPENCV_SAMPLES / "right%02d.jpg"), "chessboard:9x6:0.030")


def test_track_is_the_clis_on_bouguets_left_images():
    """asv.track gives the dict `asv track --json` prints on the same frames: Bouguet's left images
    (left01 .. left14 without left10), his left camera from OpenCV's sample file."""
    src = "images:" + str(OPENCV_SAMPLES / "left%02d.jpg")
    cam, target = str(OPENCV_SAMPLES / "left_intrinsics.yml"), "chessboard:9x6:0.030"
    r = asv.track(src, cam, target)
    assert_same(r, cli("track", "--source", src, "--camera", cam, "--target", target), rel=1e-12)
    whole = asv.track(src, cam, target, whole_images=True)
    assert_same(whole, cli("track", "--source", src, "--camera", cam, "--target", target, "--whole-images"), rel=1e-12)
    assert whole["summary"]["region_searches"] == 0
    cv = asv.track(src, cam, target, filter="cv")
    assert cv["summary"]["filter"] == "cv" and r["summary"]["filter"] == "imm"
    assert_same(cv, cli("track", "--source", src, "--camera", cam, "--target", target, "--filter", "cv"), rel=1e-12)
    s = r["summary"]
    assert (s["frames_read"], s["detected"], s["skipped"], s["clock"]) == (13, 13, 1, "fps")
    assert s["skipped_frames"][0]["index"] == 10
    assert all(f["cMo"] is None or 0.2 < f["cMo"]["translation_m"][2] < 1.0 for f in r["frames"])
    with pytest.raises(asv.InputError):
        asv.track("webcam:0", cam, target)
