#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""Every input file asv reads, corrupted byte-wise, through every subcommand that reads it.

Usage: corrupt_inputs_test.py ASV_EXE SOURCE_DIR

The review finding behind it: every `--json` error path used to abort (SIGABRT, nlohmann's
type_error.316) when the message quoted bytes of the input that were not UTF-8. Here each valid
original (config/, data/visp/, a rig, a points CSV, a Kalibr AprilGrid YAML, an LCM log made by
`asv sim`) is truncated (0 bytes included), bit-flipped, overwritten, given random bytes, invalid
UTF-8, NUL bytes, huge numbers, NaN/inf text and very long lines; PNGs and the LCM log also get
their headers and length fields broken. Each run must
  - not die by a signal, and exit 0, 2 or 3 (0: some corruptions leave a valid file, e.g. a byte
    flipped in a comment; 1, internal error, is a failure);
  - with --json: print exactly one JSON object on stdout (strict UTF-8, strict JSON), with a
    non-empty "error" and "kind" "input" (exit 2) or "degenerate" (exit 3) when it fails;
  - without --json: print a line starting "asv: error:" on stderr when it fails.
`asv echo` has no --json: every line it prints must be a JSON object (strict UTF-8). `asv sim`
may also exit 3 with its summary: the run did not converge, which is no error.

Runs that simulate (a scenario that still parses) get a time limit after which they count as
"ran, not crashed" (`timeout` in the summary) and are killed; elsewhere a timeout is a failure.

Each asv process spends ~0.35 s loading its libraries, so by default each target runs a sample
of its corruptions (one per family, the ones about the review finding first), all with --json and
one in four also without: ~300 runs, ~2 min on two cores. Deterministic: random.Random(2026).
Environment: ASV_CORRUPT_FULL=1 every corruption, both modes (~2600 runs); ASV_CORRUPT_JOBS=N
parallel runs (2); ASV_CORRUPT_ONLY=REGEX the targets whose name matches; ASV_CORRUPT_VERBOSE=1
one line per run; ASV_CORRUPT_KEEP=DIR keeps the inputs of failing runs.
"""

import json
import math
import os
import random
import re
import shlex
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time
import zlib
from collections import Counter, OrderedDict
from concurrent.futures import ThreadPoolExecutor

SEED = 2026
WORKERS = 2
NO_GNUPLOT = {"PATH": "/nonexistent"}  # asv sim plots only when `command -v gnuplot` finds it

# ---------------------------------------------------------------------------------------------
# Corruptions. Each one is a splice, (kind, offset, a, b, new): the file's bytes [a, b) replaced by
# `new`; `offset` is where the file was changed (-1: the whole file), as the failure report says.

BAD_UTF8 = OrderedDict([
    ("bom-ff-fe", b"\xff\xfe"),
    ("lone-ff", b"\xff"),
    ("lone-continuation-80", b"\x80"),
    ("continuations-bf80bf", b"\xbf\x80\xbf"),
    ("overlong-slash-c0af", b"\xc0\xaf"),
    ("overlong-3-e080af", b"\xe0\x80\xaf"),
    ("overlong-4-f08080af", b"\xf0\x80\x80\xaf"),
    ("surrogate-eda080", b"\xed\xa0\x80"),
    ("truncated-euro-e282", b"\xe2\x82"),
    ("above-u10ffff-f4908080", b"\xf4\x90\x80\x80"),
    ("latin1-e9", b"caf\xe9"),
])
DBL_MAX_DIGITS = b"%d.0" % (2**1024 - 2**971)  # 309 digits: DBL_MAX written out
HUGE = [b"1e400", b"-1e400", b"1e308*10", b"99999999999999999999", b"-99999999999999999999", b"1e-400",
        b"0x7fffffffffffffff", b"1" + DBL_MAX_DIGITS]
NANINF = [b"nan", b"NaN", b".nan", b".NaN", b"-nan", b"inf", b"-inf", b".inf", b"-.inf", b"Infinity", b"1e308"]

NUMBER = re.compile(rb"(?<![\w.])[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?![\w.])")


def number_spans(data, kind):
    """Spans of numbers outside comments (YAML '#', XML <!-- --> and tags): the values a reader parses."""
    if kind == "xml":
        masked = re.sub(rb"<!--.*?-->", lambda m: b" " * len(m.group(0)), data, flags=re.S)
        masked = re.sub(rb"<[^>]*>", lambda m: b" " * len(m.group(0)), masked)
        return [m.span() for m in NUMBER.finditer(masked)]
    spans, pos = [], 0
    for line in data.split(b"\n"):
        code = line.split(b"#", 1)[0] if kind == "yaml" else line
        spans += [(pos + a, pos + b) for a, b in (m.span() for m in NUMBER.finditer(code))]
        pos += len(line) + 1
    return spans


def key_offsets(data):
    """Offsets of the first character of every YAML key outside comments."""
    out, pos = [], 0
    for line in data.split(b"\n"):
        m = re.match(rb"^(\s*(?:-\s+)?)([A-Za-z_]\w*)\s*:", line)
        if m:
            out.append(pos + len(m.group(1)))
        for m in re.finditer(rb"[{,]\s*([A-Za-z_]\w*)\s*:", line.split(b"#", 1)[0]):
            out.append(pos + m.start(1))
        pos += len(line) + 1
    return out


def apply(data, c):
    _, _, a, b, new = c
    return data[:a] + new + data[b:]


def byte_corruptions(data, rng, n_random):
    """Corruptions that apply to any file, text or binary."""
    L = len(data)
    out = [("truncate", 0, 0, L, b"")]
    for cut in sorted({1, L // 4, L // 2, L - 1} | {rng.randrange(1, L) for _ in range(n_random)}):
        if 0 < cut < L:
            out.append(("truncate", cut, cut, L, b""))
    for _ in range(n_random * 2):
        i = rng.randrange(L)
        out.append(("flip-byte", i, i, i + 1, bytes([data[i] ^ rng.randrange(1, 256)])))
    for _ in range(n_random):
        i = rng.randrange(L)
        out.append(("set-high-bit", i, i, i + 1, bytes([data[i] | 0x80])))
    for _ in range(n_random):
        i, n = rng.randrange(L + 1), rng.randrange(1, 17)
        out.append(("insert-random-%d" % n, i, i, i, bytes(rng.randrange(256) for _ in range(n))))
    for _ in range(n_random):
        i, n = rng.randrange(L), rng.randrange(1, 17)
        out.append(("overwrite-random-%d" % n, i, i, i + n, bytes(rng.randrange(256) for _ in range(n))))
    out.append(("all-random-bytes", -1, 0, L, bytes(rng.randrange(256) for _ in range(L))))
    out.append(("all-nul-bytes", -1, 0, L, b"\x00" * L))
    for _ in range(2):
        i = rng.randrange(L + 1)
        out.append(("insert-nul", i, i, i, b"\x00"))
    i = rng.randrange(L)
    out.append(("overwrite-nul", i, i, i + 1, b"\x00"))
    for name, seq in BAD_UTF8.items():
        i = rng.randrange(L + 1)
        out.append(("insert-utf8:" + name, i, i, i, seq))
    return out


def text_corruptions(data, kind, rng, n_random=3):
    """Byte corruptions plus the ones aimed at the values a parser quotes back in its message."""
    out = byte_corruptions(data, rng, n_random)
    nums = number_spans(data, kind)
    keys = key_offsets(data) if kind == "yaml" else []
    if nums:
        for name, seq in BAD_UTF8.items():
            a, b = rng.choice(nums)
            out.append(("number-replaced-by-utf8:" + name, a, a, b, seq))
            a, b = rng.choice(nums)
            out.append(("number-suffixed-utf8:" + name, b, b, b, seq))
        for value in HUGE + NANINF:
            a, b = rng.choice(nums)
            out.append(("number-replaced-by:" + value[:24].decode(), a, a, b, value))
        a, b = rng.choice(nums)
        out.append(("number-with-nul", a, a, b, b"1\x000"))
        a, b = rng.choice(nums)
        out.append(("number-100k-digits", a, a, b, b"1" * 100000))
        a, b = rng.choice(nums)
        out.append(("number-100k-bad-utf8", a, a, b, b"\xff" * 100000))
    for name in ("lone-ff", "overlong-slash-c0af", "surrogate-eda080"):
        if keys:
            i = rng.choice(keys)
            out.append(("key-with-utf8:" + name, i, i, i + 1, BAD_UTF8[name]))
    line_starts = [0] + [m.end() for m in re.finditer(rb"\n", data)][:-1]
    i = rng.choice(line_starts)
    out.append(("long-line-200k", i, i, i, b"a" * 200000 + b"\n"))
    i = rng.choice(line_starts)
    out.append(("long-line-200k-no-newline", i, i, i, b"x" * 200000))
    L = len(data)
    out.append(("appended-1MB-line", L, L, L, b"9" * (1 << 20)))
    out.append(("appended-bad-utf8-line", L, L, L, b"\n\xff\xfe\xc0\xaf: \xed\xa0\x80\n"))
    return out


def png_chunks(data):
    """(offset, length, type) of every chunk of a PNG."""
    out, i = [], 8
    while i + 8 <= len(data):
        (n,) = struct.unpack(">I", data[i:i + 4])
        out.append((i, n, data[i + 4:i + 8]))
        i += 12 + n
    return out


def chunk_splice(data, off, body_offset, new, fix_crc):
    """(a, b, bytes): the chunk at `off` with `new` written into its data, its CRC fixed if asked."""
    (n,) = struct.unpack(">I", data[off:off + 4])
    body = bytearray(data[off + 8:off + 8 + n])
    body[body_offset:body_offset + len(new)] = new
    crc = struct.pack(">I", zlib.crc32(data[off + 4:off + 8] + bytes(body)) & 0xffffffff) if fix_crc else data[off + 8 + n:off + 12 + n]
    return off + 8, off + 12 + n, bytes(body) + crc


def png_corruptions(data, rng):
    out = byte_corruptions(data, rng, 2)
    chunks = png_chunks(data)
    ihdr = next(c for c in chunks if c[2] == b"IHDR")[0]
    idat = next(c for c in chunks if c[2] == b"IDAT")[0]
    for w, h, fix in ((0x7fffffff, 0x7fffffff, True), (1000000, 1000000, True), (0, 480, True), (640, 0, True),
                      (65535, 65535, True), (1, 1, True), (0xffffffff, 0xffffffff, False)):
        out.append(("png-ihdr-%dx%d%s" % (w, h, "" if fix else "-bad-crc"), ihdr) + chunk_splice(data, ihdr, 0, struct.pack(">II", w, h), fix))
    out.append(("png-bit-depth-7", ihdr + 16) + chunk_splice(data, ihdr, 8, b"\x07", True))
    out.append(("png-color-type-5", ihdr + 17) + chunk_splice(data, ihdr, 9, b"\x05", True))
    out.append(("png-idat-length-huge", idat, idat, idat + 4, struct.pack(">I", 0x7ffffff0)))
    out.append(("png-idat-zlib-garbage", idat + 8) + chunk_splice(data, idat, 0, bytes(rng.randrange(256) for _ in range(64)), True))
    out.append(("png-bad-signature", 3, 3, 4, b"X"))
    out.append(("png-only-signature", 8, 8, len(data), b""))
    return out


LCM_MAGIC = 0xEDA1DA01


def lcm_events(data):
    """Offsets of the event headers of an LCM log: sync word, event number, time, lengths."""
    out, i = [], 0
    while i + 28 <= len(data):
        magic, _, _, clen, dlen = struct.unpack(">IqqiI", data[i:i + 28])
        if magic != LCM_MAGIC:
            break
        out.append(i)
        i += 28 + clen + dlen
    return out


def lcm_corruptions(data, rng):
    out = byte_corruptions(data, rng, 3)
    events = lcm_events(data)
    if len(events) < 2:
        raise RuntimeError("the LCM log has fewer than 2 events")
    for e in (events[0], events[len(events) // 2], events[-1]):
        clen, dlen = struct.unpack(">iI", data[e + 20:e + 28])
        for name, c, d in (("channel-len-0", 0, dlen), ("channel-len-huge", 0x7fffffff, dlen), ("channel-len-negative", -1, dlen),
                           ("channel-len-999", 999, dlen), ("data-len-huge", clen, 0x7ffffff0), ("data-len-0", clen, 0),
                           ("data-len-0xffffffff", clen, 0xffffffff), ("data-len-plus-1", clen, dlen + 1)):
            out.append(("lcm-" + name, e + 20, e + 20, e + 28, struct.pack(">iI", c, d)))
        ch = e + 28
        for name, seq in (("lone-ff", b"\xff"), ("overlong-slash-c0af", b"\xc0\xaf"), ("nul", b"\x00")):
            out.append(("lcm-channel-byte-" + name, ch, ch, ch + len(seq), seq))
        # The message: its 8-byte type hash, then the fields (array lengths, strings).
        body = ch + clen
        out.append(("lcm-type-hash-garbage", body, body, body + 8, bytes(rng.randrange(256) for _ in range(8))))
        for _ in range(3):
            i = body + 8 + rng.randrange(max(1, dlen - 12))
            out.append(("lcm-body-0x7fffffff", i, i, i + 4, b"\x7f\xff\xff\xff"))
    e1 = events[1]
    out.append(("lcm-event-number-negative", e1 + 4, e1 + 4, e1 + 12, struct.pack(">q", -5)))
    out.append(("lcm-timestamp-huge", e1 + 12, e1 + 12, e1 + 20, struct.pack(">q", 2**62)))
    out.append(("lcm-timestamp-zero-last", events[-1] + 12, events[-1] + 12, events[-1] + 20, struct.pack(">q", 0)))
    return out


# ---------------------------------------------------------------------------------------------
# Fixtures

def euler_xyz_deg(rx, ry, rz):
    """R = Rz Ry Rx (fixed-axis XYZ, MATH.md §0)."""
    a, b, c = (math.radians(v) for v in (rx, ry, rz))
    Rx = [[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]]
    Ry = [[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]]
    Rz = [[math.cos(c), -math.sin(c), 0], [math.sin(c), math.cos(c), 0], [0, 0, 1]]
    return matmul(Rz, matmul(Ry, Rx))


def matmul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def matvec(A, v):
    return [sum(A[i][k] * v[k] for k in range(3)) for i in range(3)]


def transpose(A):
    return [[A[j][i] for j in range(3)] for i in range(3)]


def quaternion_wxyz(R):
    w = math.sqrt(max(0.0, 1 + R[0][0] + R[1][1] + R[2][2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1 + R[0][0] - R[1][1] - R[2][2])) / 2, R[2][1] - R[1][2])
    y = math.copysign(math.sqrt(max(0.0, 1 - R[0][0] + R[1][1] - R[2][2])) / 2, R[0][2] - R[2][0])
    z = math.copysign(math.sqrt(max(0.0, 1 - R[0][0] - R[1][1] + R[2][2])) / 2, R[1][0] - R[0][1])
    n = math.sqrt(w * w + x * x + y * y + z * z)
    return [w / n, x / n, y / n, z / n]


def paper_rig():
    """c2Mc1 = eMc2^-1 eMc1 of the reference set-up (config/paper/reference.yaml)."""
    R1, t1 = euler_xyz_deg(-3.2, 1.3, 2.7), [-0.0103, 0.0603, 0.1357]
    R2, t2 = euler_xyz_deg(1.1, -2.4, 1.6), [0.0092, -0.0583, 0.1316]
    R = matmul(transpose(R2), R1)
    t = matvec(transpose(R2), [a - b for a, b in zip(t1, t2)])
    return R, t


def axis_angle(u, a):
    """Rodrigues: the rotation by a about the unit vector u."""
    c, s_, C = math.cos(a), math.sin(a), 1 - math.cos(a)
    x, y, z = u
    return [[c + x * x * C, x * y * C - z * s_, x * z * C + y * s_],
            [y * x * C + z * s_, c + y * y * C, y * z * C - x * s_],
            [z * x * C - y * s_, z * y * C + x * s_, c + z * z * C]]


def visp_pose_yaml(R, t):
    """vpPoseVector YAML (theta-u), the layout of ViSP's pose_cPo_%d.yaml (angle < pi)."""
    angle = math.acos(max(-1.0, min(1.0, (R[0][0] + R[1][1] + R[2][2] - 1) / 2)))
    k = angle / (2 * math.sin(angle)) if angle > 1e-12 else 0.5
    tu = [k * (R[2][1] - R[1][2]), k * (R[0][2] - R[2][0]), k * (R[1][0] - R[0][1])]
    return ("rows: 6\ncols: 1\ndata:\n" + "".join("  - [%.17g]\n" % v for v in list(t) + tu)).encode()


def camera_joint_recording():
    """A pan joint's recording for asv camera-joints: 7 views of a still target about a line in
    {E} (readings offset by 1 deg), eMc at the kinematic zero, and the readings file."""
    u = [0.0, 1.0, 0.0]
    p = [-0.01, 0.06, 0.10]
    R0, t0 = euler_xyz_deg(-3.2, 1.3, 2.7), [-0.0103, 0.0603, 0.1357]       # eMc at zero
    Ro, to = euler_xyz_deg(150, 5, -10), [0.02, -0.03, 0.45]                 # c0Mo
    Reo, teo = matmul(R0, Ro), [a + b for a, b in zip(matvec(R0, to), t0)]  # eMo
    files = {"joints/eMc.yaml": visp_pose_yaml(R0, t0)}
    lines = ["unit: deg", "reference: 3", "views:"]
    for k in range(7):
        th = math.radians((k - 3) * 4.0)
        Ra = axis_angle(u, th)
        ta = [a - b for a, b in zip(p, matvec(Ra, p))]
        Rc, tc = matmul(Ra, R0), [a + b for a, b in zip(matvec(Ra, t0), ta)]   # eMc(theta)
        RcT = transpose(Rc)
        R, t = matmul(RcT, Reo), matvec(RcT, [a - b for a, b in zip(teo, tc)])  # cMo = eMc^-1 eMo
        files["joints/pose_cPo_%d.yaml" % k] = visp_pose_yaml(R, t)
        lines.append("  - {index: %d, reading: %.17g}" % (k, math.degrees(th) + 1.0))
    files["joints/readings.yaml"] = ("\n".join(lines) + "\n").encode()
    return files


def points_csv(R, t, cam1, cam2):
    """Pixel pairs of points 0.5-0.8 m in front of camera 1 (pinhole, the tiny k ignored)."""
    lines = ["# pixel pairs u1,v1,u2,v2 (px), made by corrupt_inputs_test.py", "u1,v1,u2,v2"]
    for i in range(12):
        P = [-0.1 + 0.02 * i, 0.05 - 0.01 * i, 0.5 + 0.025 * i]
        Q = [a + b for a, b in zip(matvec(R, P), t)]
        u1, v1 = cam1[0] * P[0] / P[2] + cam1[2], cam1[1] * P[1] / P[2] + cam1[3]
        u2, v2 = cam2[0] * Q[0] / Q[2] + cam2[2], cam2[1] * Q[1] / Q[2] + cam2[3]
        lines.append("%.6f,%.6f,%.6f,%.6f" % (u1, v1, u2, v2))
    return ("\n".join(lines) + "\n").encode()


def camera_yaml_intrinsics(path):
    vals = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            m = re.match(r"^(\w+):\s*([-+0-9.eE]+)", line)
            if m:
                vals[m.group(1)] = float(m.group(2))
    return [vals["fx_px"], vals["fx_px"] * vals["mu"], vals["u0_px"], vals["v0_px"]]


# ---------------------------------------------------------------------------------------------
# Targets: one input kind through one command. `files` maps names in the run directory to their
# valid contents (bytes) or to a source file (symlinked); `victim` is the one that gets corrupted.

class Target:
    def __init__(self, name, kind, files, victim, n, argv, json_flag=True, timeout=30.0, timeout_ok=False,
                 corruptions=None, echo=False, victims=None, not_converged_ok=False, env=None):
        self.name, self.kind, self.files, self.victim, self.n = name, kind, files, victim, n
        self.argv, self.json_flag, self.timeout, self.timeout_ok = argv, json_flag, timeout, timeout_ok
        self.corruptions, self.echo = corruptions, echo
        self.victims = victims  # several candidate victims: each corruption picks one (seeded)
        # asv sim: exit 3 with its summary ("converged": false) is a servo run that did not
        # converge (the quick scenario's one step never does), not an error.
        self.not_converged_ok = not_converged_ok
        self.env = env


def materialize(run_dir, files, victim=None, corrupted=None):
    for name, content in files.items():
        path = os.path.join(run_dir, name)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        if name == victim:
            with open(path, "wb") as f:
                f.write(corrupted)
        elif isinstance(content, bytes):
            with open(path, "wb") as f:
                f.write(content)
        else:
            os.symlink(content, path)


def content_of(files, name):
    c = files[name]
    if isinstance(c, bytes):
        return c
    with open(c, "rb") as f:
        return f.read()


def run_asv(argv, timeout, env=None):
    """(returncode or None on timeout, stdout, stderr, seconds)."""
    t0 = time.monotonic()
    try:
        p = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True,
                             env=None if env is None else dict(os.environ, **env))
    except OSError as e:  # e.g. the executable being relinked: a failure of this run, not of the test
        return "not started", b"", str(e).encode(), 0.0
    try:
        out, err = p.communicate(timeout=timeout)
        code = p.returncode
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        out, err = p.communicate()
        code = None
    return code, out, err, time.monotonic() - t0


def strict_json(text):
    def no_constant(name):
        raise ValueError("non-JSON constant " + name)
    return json.loads(text, parse_constant=no_constant)


def check(target, json_mode, code, out, err):
    """The list of what is wrong with one run (empty: fine)."""
    problems = []
    if code == "not started":
        return ["asv could not be started: " + err.decode()]
    if code is None:
        if not target.timeout_ok:
            problems.append("no exit within %.0f s (hang)" % target.timeout)
        return problems
    if code < 0:
        problems.append("killed by signal %d (%s)" % (-code, signal.Signals(-code).name if -code in signal.valid_signals() else "?"))
        return problems
    if code > 128:
        problems.append("exit code %d (128+%d: a signal, as the shell reports it)" % (code, code - 128))
    elif code == 1:
        problems.append("exit code 1 (internal error)")
    elif code not in (0, 2, 3):
        problems.append("exit code %d (expected 0, 2 or 3)" % code)
    if target.echo:
        try:
            text = out.decode("utf-8", "strict")
            for n, line in enumerate(text.splitlines(), 1):
                if not isinstance(strict_json(line), dict):
                    problems.append("stdout line %d is not a JSON object" % n)
                    break
        except (UnicodeDecodeError, ValueError) as e:
            problems.append("stdout is not JSON lines in UTF-8: %s" % str(e)[:200])
        if code != 0 and not any(l.startswith(b"asv: error:") for l in err.splitlines()):
            problems.append('no line "asv: error: ..." on stderr')
        return problems
    if json_mode:
        try:
            j = strict_json(out.decode("utf-8", "strict"))
        except (UnicodeDecodeError, ValueError) as e:
            problems.append("stdout is not one JSON object in UTF-8: %s" % str(e)[:200])
            return problems
        if not isinstance(j, dict):
            problems.append("stdout is JSON but not an object")
        elif code == 3 and target.not_converged_ok and j.get("converged") is False and "error" not in j:
            pass
        elif code == 0 and "kind" in j and isinstance(j.get("error"), str):  # (calibrate-sim's "error" is vs the truth)
            problems.append('exit code 0 with an error object {"error", "kind"}')
        elif code != 0:
            if not isinstance(j.get("error"), str) or not j["error"]:
                problems.append('JSON has no non-empty "error"')
            if j.get("kind") not in ("input", "degenerate"):
                problems.append('JSON "kind" is %r, expected "input" or "degenerate"' % (j.get("kind"),))
            if (code == 2) != (j.get("kind") == "input"):
                problems.append('exit code %d with "kind" %r' % (code, j.get("kind")))
    elif code == 3 and target.not_converged_ok and out.startswith(b"NOT converged"):
        pass
    elif code != 0 and not any(l.startswith(b"asv: error:") for l in err.splitlines()):
        problems.append('no line "asv: error: ..." on stderr')
    return problems


def build_targets(asv, src):
    cfg = os.path.join(src, "config")
    visp = os.path.join(src, "data", "visp")
    robot = os.path.join(cfg, "robots", "staubli_6r.yaml")
    c1, c2 = os.path.join(cfg, "cameras", "paper_c1.yaml"), os.path.join(cfg, "cameras", "paper_c2.yaml")
    xml = os.path.join(visp, "visp-3.7-franka-eye-to-hand", "franka_camera_visp.xml")
    scenario = os.path.join(cfg, "scenario", "default.yaml")
    reference = os.path.join(cfg, "paper", "reference.yaml")
    panda = os.path.join(visp, "visp-3.5-panda-poses")
    in_hand = os.path.join(visp, "visp-3.7-franka-eye-in-hand")
    to_hand = os.path.join(visp, "visp-3.7-franka-eye-to-hand")

    R, t = paper_rig()
    q = quaternion_wxyz(R)
    c2Mc1 = "c2Mc1: {translation_m: [%.17g, %.17g, %.17g], quaternion_wxyz: [%.17g, %.17g, %.17g, %.17g]}\n" % (*t, *q)
    rig = ("# camera 1 and 2 of the paper's reference set-up (MATH.md §6); c2Mc1 = eMc2^-1 eMc1\n"
           "camera1: cameras/paper_c1.yaml\ncamera2: cameras/paper_c2.yaml\n" + c2Mc1).encode()
    rig_xml = ("# both cameras from ViSP's calibrated eye-to-hand XML\ncamera1: camera.xml\ncamera2: camera.xml\n" + c2Mc1).encode()
    points = points_csv(R, t, camera_yaml_intrinsics(c1), camera_yaml_intrinsics(c2))
    xml_pixels = b"u1,v1,u2,v2\n320,240,300,241\n100,100,90,101\n500,400,480,399\n"
    kalibr = (b"# Kalibr AprilGrid target (kalibr_create_target_pdf --type apriltag)\n"
              b"target_type: 'aprilgrid'\ntagCols: 6\ntagRows: 6\ntagSize: 0.04\ntagSpacing: 0.3\ntagFamily: t36h11\n")
    with open(scenario, "rb") as f:
        sc = f.read()
    # A scenario that still parses runs a simulation: this one is quick (no calibration run,
    # 1 servo step), so every corruption can go through `asv sim`.
    fast = re.sub(rb"(?m)^calibration:\n(?:  .*\n)+", b"calibration_error: {rotation_deg: 0.5, translation_mm: 2}\n", sc)
    fast = re.sub(rb"(?m)^max_steps: \d+", b"max_steps: 1", fast)
    assert b"calibration_error" in fast and b"max_steps: 1" in fast, "config/scenario/default.yaml changed shape"
    # The default scenario's scene file, its photographs named by absolute path (they stay in data/).
    with open(os.path.join(cfg, "scenes", "table.yaml"), "rb") as f:
        table = f.read().replace(b"../../data/", (src + "/data/").encode())
    sc_files = {"robots/staubli_6r.yaml": robot, "cameras/paper_c1.yaml": c1, "cameras/paper_c2.yaml": c2, "scenes/table.yaml": table}
    pose_names = ["pose_%s_%d.yaml" % (k, i) for k in ("fPe", "cPo") for i in range(1, 9)]
    poses = {"poses/" + n: os.path.join(panda, n) for n in pose_names}

    joints = camera_joint_recording()

    def camera_joints(d, o):
        return [asv, "camera-joints", "--cMo", d + "/joints/pose_cPo_%d.yaml", "--readings", d + "/joints/readings.yaml",
                "--eMc", d + "/joints/eMc.yaml"] + o

    rig_files = {"rig.yaml": rig, "points.csv": points, "cameras/paper_c1.yaml": c1, "cameras/paper_c2.yaml": c2}
    image1 = os.path.join(to_hand, "franka_image-1.png")

    def reconstruct(d, o):
        return [asv, "reconstruct", "--rig", d + "/rig.yaml", "--points", d + "/points.csv"] + o

    def poses_cmd(target_spec, d, o):
        return [asv, "poses", "--images", d + "/img/franka_image-%d.png", "--camera", d + "/camera.xml",
                "--target", target_spec.replace("DIR", d), "--output-dir", d + "/out" + "".join(o)] + o

    # Sample sizes (n): about 0.35 s of dynamic loading per asv process on this machine, so ~3 min
    # hold some 450 runs; ASV_CORRUPT_FULL=1 runs every corruption of every target instead.
    T = [
        Target("fk --robot", "robot YAML", {"robot.yaml": robot}, "robot.yaml", 20,
               lambda d, o: [asv, "fk", "--robot", d + "/robot.yaml", "--joints-deg", "0,0,0,0,0,0"] + o),
        Target("reconstruct --rig", "rig YAML", rig_files, "rig.yaml", 18, reconstruct),
        Target("reconstruct --rig (camera1 YAML)", "camera YAML", rig_files, "cameras/paper_c1.yaml", 14, reconstruct),
        Target("reconstruct --rig (camera XML)", "ViSP camera XML", {"rig.yaml": rig_xml, "points.csv": xml_pixels, "camera.xml": xml},
               "camera.xml", 10, reconstruct),
        Target("reconstruct --points", "points CSV", rig_files, "points.csv", 16, reconstruct),
        Target("poses --camera", "ViSP camera XML", {"camera.xml": xml, "img/franka_image-1.png": image1}, "camera.xml", 12,
               lambda d, o: poses_cmd("apriltag:36h11:0.048", d, o)),
        Target("poses --images", "PNG image", {"camera.xml": os.path.join(in_hand, "franka_camera.xml"),
                                               "img/franka_image-1.png": os.path.join(in_hand, "franka_image-1.png")},
               "img/franka_image-1.png", 22, lambda d, o: poses_cmd("chessboard:9x6:0.0236", d, o), corruptions="png"),
        Target("poses --target aprilgrid:FILE", "Kalibr AprilGrid YAML", {"grid.yaml": kalibr, "camera.xml": xml, "img/franka_image-1.png": image1},
               "grid.yaml", 12, lambda d, o: poses_cmd("aprilgrid:DIR/grid.yaml", d, o)),
        Target("paper reconstruct --config", "paper reference YAML", dict(sc_files, **{"paper/reference.yaml": reference}),
               "paper/reference.yaml", 16, lambda d, o: [asv, "paper", "reconstruct", "--config", d + "/paper/reference.yaml"] + o),
        Target("handeye", "ViSP pose YAML", poses, None, 20,
               lambda d, o: [asv, "handeye", "--rMe", d + "/poses/pose_fPe_%d.yaml", "--cMo", d + "/poses/pose_cPo_%d.yaml"] + o,
               victims=sorted(poses)),
        Target("compare", "ViSP pose YAML", poses, None, 10,
               lambda d, o: [asv, "compare", "--rMe", d + "/poses/pose_fPe_%d.yaml", "--cMo", d + "/poses/pose_cPo_%d.yaml",
                             "--repeat", "1"] + o, victims=sorted(poses)),
        # A scenario that still parses runs a simulation: the quick one (no calibration run, 1
        # servo step, ~1.5 s) takes any corruption; default.yaml (15 calibration views and up to
        # 200 steps, ~5 s) only those certain to stop its loading; a run past its time limit
        # counts as "ran, not crashed". No gnuplot on their PATH: the plots cost more than the run.
        Target("sim --config (quick scenario)", "scenario YAML", dict(sc_files, **{"scenario/quick.yaml": fast}), "scenario/quick.yaml", 12,
               lambda d, o: [asv, "sim", "--config", d + "/scenario/quick.yaml", "--out", d + "/sim" + "".join(o)] + o,
               timeout=20.0, timeout_ok=True, not_converged_ok=True, env=NO_GNUPLOT),
        Target("sim --config (default.yaml)", "scenario YAML", dict(sc_files, **{"scenario/default.yaml": scenario}), "scenario/default.yaml", 8,
               lambda d, o: [asv, "sim", "--config", d + "/scenario/default.yaml", "--out", d + "/sim" + "".join(o)] + o,
               timeout=8.0, timeout_ok=True, corruptions="scenario-breaking", not_converged_ok=True, env=NO_GNUPLOT),
        Target("calibrate-sim --config", "scenario YAML", dict(sc_files, **{"scenario/default.yaml": scenario}), "scenario/default.yaml", 6,
               lambda d, o: [asv, "calibrate-sim", "--config", d + "/scenario/default.yaml", "--views", "3"] + o,
               timeout=20.0, timeout_ok=True),
        Target("calibrate-sim --target aprilgrid:FILE", "Kalibr AprilGrid YAML",
               dict(sc_files, **{"scenario/default.yaml": scenario, "grid.yaml": kalibr}), "grid.yaml", 6,
               lambda d, o: [asv, "calibrate-sim", "--config", d + "/scenario/default.yaml", "--views", "3",
                             "--target", "aprilgrid:" + d + "/grid.yaml"] + o, timeout=20.0, timeout_ok=True),
        Target("camera-joints --readings", "camera-joint readings YAML", joints, "joints/readings.yaml", 14, camera_joints),
        Target("camera-joints --cMo / --eMc", "ViSP pose YAML", joints, None, 10, camera_joints,
               victims=sorted(n for n in joints if n != "joints/readings.yaml")),
        Target("node robot --config", "scenario YAML", dict(sc_files, **{"scenario/default.yaml": scenario}), "scenario/default.yaml", 6,
               lambda d, o: [asv, "node", "robot", "--config", d + "/scenario/default.yaml", "--lcm-url", "memq://",
                             "--duration", "0.1"] + o),
    ]
    return T, dict(sc_files, **{"scenario/quick.yaml": fast})


def make_log(asv, tmp, quick_files):
    """An LCM log of a quick simulated run: the input of asv echo and asv node."""
    d = os.path.join(tmp, "log_source")
    three_steps = re.sub(rb"(?m)^max_steps: \d+", b"max_steps: 3", quick_files["scenario/quick.yaml"])
    materialize(d, dict(quick_files, **{"scenario/quick.yaml": three_steps}))
    log = os.path.join(d, "run.lcmlog")
    code, _, err, _ = run_asv([asv, "sim", "--config", d + "/scenario/quick.yaml", "--out", d + "/sim",
                               "--lcm-url", "file://" + log + "?mode=w"], 120, NO_GNUPLOT)
    if code not in (0, 3) or not os.path.exists(log):  # 3: not converged in 3 steps
        raise RuntimeError("asv sim could not write the LCM log (exit %s): %r" % (code, err[:300]))
    with open(log, "rb") as f:
        return f.read()


def family(kind):
    """A corruption's family: its kind without the random length and the UTF-8 sequence's name."""
    return re.sub(r"-\d+$", "", kind.split(":")[0])


# The order in which families are sampled: what the review finding was about comes first.
PRIORITY = ["truncate", "number-replaced-by-utf8", "number-suffixed-utf8", "key-with-utf8", "insert-utf8", "number-replaced-by",
            "all-random-bytes", "flip-byte", "number-100k-bad-utf8", "appended-bad-utf8-line", "set-high-bit", "insert-nul",
            "number-with-nul", "overwrite-random", "insert-random", "all-nul-bytes", "overwrite-nul", "number-100k-digits",
            "long-line-200k", "long-line-200k-no-newline", "appended-1MB-line"]
FIRST_VALUES = ["1e400", "nan", "1e308*10", "99999999999999999999", ".inf", "-1e400"]


def corruptions_for(target, data, rng):
    """Every corruption of this target's kind of file (FULL mode runs them all)."""
    if target.corruptions == "png":
        return png_corruptions(data, rng)
    if target.corruptions == "lcm":
        return lcm_corruptions(data, rng)
    kind = {"ViSP camera XML": "xml", "points CSV": "csv"}.get(target.kind, "yaml")
    every = text_corruptions(data, kind, rng)
    L = len(data)
    if target.corruptions == "scenario-breaking":
        # Only what should stop loadScenario before the seconds-long calibration and servo run: an
        # empty or cut file, not a YAML mapping, a broken key, or a value replaced by something
        # that is not a finite number. (A broken optional key, e.g. 'views', still runs: the
        # time limit is there for that.)
        not_finite = {"nan", "NaN", ".nan", ".NaN", "inf", "-inf", ".inf", "-.inf", "1e400", "-1e400", "1e308*10", "Infinity"}
        every = [c for c in every if (c[0] == "truncate" and c[1] in (0, L // 4)) or c[0].startswith("all-")
                 or family(c[0]) in ("number-replaced-by-utf8", "number-suffixed-utf8", "key-with-utf8", "number-with-nul",
                                     "number-100k-bad-utf8")
                 or (c[0].startswith("number-replaced-by:") and c[0].split(":", 1)[1] in not_finite)]
    return every


def sample(plan, n, rng, length):
    """`n` corruptions of `plan`: one per family, round after round, in PRIORITY order except that
    the format's own (png-*, lcm-*: headers, lengths) come right after truncation; within a family
    the 0-byte file, the cut in half and the non-finite numbers first."""
    groups = OrderedDict()
    for c in plan:
        groups.setdefault(family(c[0]), []).append(c)
    for f, cs in groups.items():
        rng.shuffle(cs)
        if f == "truncate":
            cs.sort(key=lambda c: (c[1] != 0, c[1] != length // 2))
        elif f == "number-replaced-by":
            rank = {v: i for i, v in enumerate(FIRST_VALUES)}
            cs.sort(key=lambda c: rank.get(c[0].split(":", 1)[1], len(rank)))
    order = [f for f in PRIORITY if f in groups]
    order = order[:1] + [f for f in groups if f not in PRIORITY] + order[1:]
    out = []
    while len(out) < min(n, len(plan)):
        for f in order:
            if groups[f] and len(out) < n:
                out.append(groups[f].pop(0))
    return out


def main():
    if len(sys.argv) != 3:
        print("usage: corrupt_inputs_test.py ASV_EXE SOURCE_DIR", file=sys.stderr)
        return 2
    asv, src = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    if not os.access(asv, os.X_OK):
        print("not an executable: " + asv, file=sys.stderr)
        return 2
    os.environ.setdefault("LCM_DEFAULT_URL", "memq://")
    started = time.monotonic()
    rng = random.Random(SEED)
    tmp = tempfile.mkdtemp(prefix="asv_corrupt_")
    try:
        return run_all(asv, src, tmp, rng, started)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def run_all(asv, src, tmp, rng, started):
    targets, quick_files = build_targets(asv, src)
    log = make_log(asv, tmp, quick_files)
    targets.append(Target("echo --lcm-url file://", "LCM log", {"run.lcmlog": log}, "run.lcmlog", 24,
                          lambda d, o: [asv, "echo", ".*", "--lcm-url", "file://" + d + "/run.lcmlog?speed=0"],
                          json_flag=False, echo=True, corruptions="lcm"))
    targets.append(Target("node controller --lcm-url file://", "LCM log", dict(quick_files, **{"run.lcmlog": log}), "run.lcmlog", 10,
                          lambda d, o: [asv, "node", "controller", "--config", d + "/scenario/quick.yaml",
                                        "--lcm-url", "file://" + d + "/run.lcmlog?speed=0"] + o, corruptions="lcm"))

    # Jobs: one corrupted file each, run with --json and, for one in four (and always for the
    # 0-byte file), without. With several candidate victims (the 16 pose files) each corruption
    # goes to one of them, drawn from the seeded generator.
    full = os.environ.get("ASV_CORRUPT_FULL", "") not in ("", "0")
    only = re.compile(os.environ.get("ASV_CORRUPT_ONLY", ""))
    jobs = []
    for ti, target in enumerate(targets):
        if not only.search(target.name):
            continue
        victims = target.victims or [target.victim]
        plans = {}
        for v in victims:
            data = content_of(target.files, v)
            plan = corruptions_for(target, data, rng)
            plans[v] = plan if full else sample(plan, target.n, rng, len(data))
        for ci in range(len(plans[victims[0]])):
            victim = victims[0] if len(victims) == 1 else rng.choice(victims)
            c = plans[victim][min(ci, len(plans[victim]) - 1)]
            if target.json_flag:
                modes = (True, False) if full or ci == 0 or rng.random() < 1 / 4 else (True,)
            else:
                modes = (None,)
            jobs.append((target, victim, c, modes, os.path.join(tmp, "t%02d" % ti, "c%03d" % ci)))

    keep = os.environ.get("ASV_CORRUPT_KEEP")
    originals = {(id(t), v): content_of(t.files, v) for t, v, _, _, _ in jobs}

    def one(job):
        target, victim, corruption, modes, run_dir = job
        materialize(run_dir, target.files, victim, apply(originals[(id(target), victim)], corruption))
        runs = []
        for json_mode in modes:
            argv = target.argv(run_dir, ["--json"] if json_mode else [])
            code, out, err, secs = run_asv(argv, target.timeout, target.env)
            runs.append((argv, code, out, err, secs, check(target, json_mode, code, out, err)))
        if keep and any(r[5] for r in runs):
            shutil.copytree(run_dir, os.path.join(keep, "%s_%s" % (os.path.basename(os.path.dirname(run_dir)), os.path.basename(run_dir))),
                            dirs_exist_ok=True)
        shutil.rmtree(run_dir, ignore_errors=True)
        return runs

    with ThreadPoolExecutor(max_workers=int(os.environ.get("ASV_CORRUPT_JOBS", WORKERS))) as pool:
        results = list(pool.map(one, jobs))

    verbose = os.environ.get("ASV_CORRUPT_VERBOSE", "") not in ("", "0")
    failures, total = 0, 0
    by_target = OrderedDict()
    for (target, victim, corruption, _, _), runs in zip(jobs, results):
        stats = by_target.setdefault(target.name, {"runs": 0, "codes": Counter(), "secs": 0.0, "kind": target.kind})
        for argv, code, out, err, secs, problems in runs:
            total += 1
            stats["runs"] += 1
            stats["codes"]["timeout" if code is None else str(code)] += 1
            stats["secs"] += secs
            if verbose:
                mode = ("--json" if "--json" in argv else "plain") if target.json_flag else ""
                print("run  %-38s %-6s exit %-7s %5.2f s  %s at %d of %s"
                      % (target.name, mode, "timeout" if code is None else code, secs, corruption[0], corruption[1], victim))
            if not problems:
                continue
            failures += 1
            print("FAIL %s [%s]: %s" % (target.name, target.kind, "; ".join(problems)))
            print("  command:    %s" % " ".join(shlex.quote(a) for a in argv))
            print("  corruption: %s at offset %d of %s (bytes [%d, %d) replaced by %d bytes)"
                  % (corruption[0], corruption[1], victim, corruption[2], corruption[3], len(corruption[4])))
            print("  exit code:  %s" % ("timeout" if code is None else code))
            print("  stdout:     %r" % out[:300])
            print("  stderr:     %r" % err[:300])
    for name, s in by_target.items():
        hist = " ".join("%s:%d" % (k, v) for k, v in sorted(s["codes"].items()))
        print("%-38s %-22s runs %4d  exit codes {%s}  %.1f s" % (name, s["kind"], s["runs"], hist, s["secs"]))
    if failures and not keep:
        print("(the run directories are gone; rerun with ASV_CORRUPT_KEEP=DIR to keep the inputs of failing runs)")
    print("corrupt_inputs_test: %d runs, %d commands x input kinds, %.1f s, %d failure(s)"
          % (total, len(by_target), time.monotonic() - started, failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
