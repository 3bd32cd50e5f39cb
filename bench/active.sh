#!/usr/bin/env bash
# Fixed rig against active cameras (docs/active.md), side by side in one run: `asv sim` with
# default.yaml, active.yaml and active_pan_tilt.yaml (a still target, the same start), and with
# conveyor.yaml and conveyor_active.yaml (a moving target); then the camera-joint calibration of
# the simulated run (`asv calibrate-sim`) over SEEDS seeds. Prints one table per part: stereo steps,
# iterations, final TRUE error (or tracking RMS), steps per second and its ratio to the fixed rig's;
# each joint's worst axis, point and zero-offset errors against the truth; the paper's hemisphere
# reconstructed with the calibrated joints at 10 settings against the same cameras as a fixed
# calibrated rig, with the scenario's encoders and with exact readings; and, as root, active.yaml and
# conveyor_active.yaml over LCM (`asv launch` in a network namespace) against the in-process runs.
# Usage: bench/active.sh [BUILD_DIR] [SEEDS=10]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
asv="${1:-$root/build}/bin/asv"
seeds="${2:-10}"
[ -x "$asv" ] || { echo "bench/active.sh: $asv missing: build first (scripts/build.sh)" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
for s in default active active_pan_tilt conveyor conveyor_active; do
  "$asv" sim --config "$root/config/scenario/$s.yaml" --out "$work/$s" --json > /dev/null || true  # exit 3 (not converged) is a figure too
done
for seed in $(seq 1 "$seeds"); do
  for s in active active_pan_tilt; do
    "$asv" calibrate-sim --config "$root/config/scenario/$s.yaml" --seed "$seed" --json > "$work/cal_${s}_$seed.json"
    "$asv" calibrate-sim --config "$root/config/scenario/$s.yaml" --seed "$seed" --exact-encoders --json > "$work/cal_${s}_${seed}_exact.json"
  done
done
python3 - "$work" "$seeds" <<'PY'
import json, sys
work, seeds = sys.argv[1], int(sys.argv[2])
def load(s): return json.load(open(f"{work}/{s}/summary.json"))
print("| scenario | servoed frame | steps with stereo | first stereo step | stereo after it | iterations | final TRUE error / tracking RMS | steps/s | vs fixed |")
print("|---|---|---|---|---|---|---|---|---|")
for fixed, actives in (("default", ["default", "active", "active_pan_tilt"]), ("conveyor", ["conveyor", "conveyor_active"])):
    base = load(fixed)["steps_per_second"]
    for s in actives:
        j = load(s); v = j["views"]
        after = "-" if v["stereo_fraction_after_first"] is None else f"{100 * v['stereo_fraction_after_first']:.1f} %"
        if "tracking" in j:
            t = j["tracking"]; err = f"RMS {t['rms_translation_mm']:.2f} mm / {t['rms_rotation_deg']:.3f} deg ({'tracked' if t['tracked'] else 'lost'})"
        else:
            t = j["final_true_error"]; err = f"{t['translation_mm']:.2f} mm / {t['rotation_deg']:.3f} deg ({'converged' if j['converged'] else 'not converged'})"
        print(f"| {s} | {'hand' if v['active_cameras'] else 'camera 1'} | {v['stereo_steps']} of {j['iterations']} ({100 * v['stereo_fraction']:.1f} %) | "
              f"{v['first_stereo_step']} | {after} | {j['iterations']} | {err} | {j['steps_per_second']:.1f} | {j['steps_per_second'] / base:.2f}x |")
print()
print(f"Camera-joint calibration, {seeds} seeds (worst and median over the seeds):")
print()
print("| scenario | camera | joint | axis error (deg) worst / median | point error (mm) worst / median | zero offset error (deg) worst / median |")
print("|---|---|---|---|---|---|")
for s in ("active", "active_pan_tilt"):
    runs = [json.load(open(f"{work}/cal_{s}_{k}.json"))["camera_joints"] for k in range(1, seeds + 1)]
    for i, first in enumerate(runs[0]):
        col = lambda key: sorted(abs(r[i]["error"][key]) for r in runs)
        med = lambda v: v[len(v) // 2]
        a, p, o = col("axis_deg"), col("point_mm"), col("zero_offset_deg")
        print(f"| {s} | {first['camera']} | {first['joint']} | {a[-1]:.4f} / {med(a):.4f} | {p[-1]:.3f} / {med(p):.3f} | {o[-1]:.4f} / {med(o):.4f} |")
print()
print(f"The paper's hemisphere (325 points) with c2Mc1 from the calibrated joints, 10 joint settings per seed, {seeds} seeds:")
print("max error with the joints against the same cameras at the same setting as a fixed calibrated rig (ratio); against that")
print("rig's error turned with the cameras, i.e. ideal joints on the fixed rig's eMci(0) (turned); and ideal joints against the")
print("fixed rig (ideal / fixed: what the direction of one and the same error does to the max error, no joint error at all).")
print()
print("| scenario | encoder readings | fixed rig at zero, max error (mm) median | with joints, max error (mm) median / worst | ratio median / worst | settings within 1.5x | turned ratio median / worst | ideal / fixed, least-most | c2Mc1 rotation error (deg) median: joints / fixed rig |")
print("|---|---|---|---|---|---|---|---|---|")
for s in ("active", "active_pan_tilt"):
    for tag, name in (("", "the scenario's (noise)"), ("_exact", "exact")):
        hs = [json.load(open(f"{work}/cal_{s}_{k}{tag}.json"))["hemisphere"] for k in range(1, seeds + 1)]
        sets = [x for h in hs for x in h["settings"]]
        med = lambda v: sorted(v)[len(v) // 2]
        fixed = [h["fixed_rig"]["max_error_mm"] for h in hs]
        err = [x["max_error_mm"] for x in sets]
        ratio = [x["ratio"] for x in sets]
        turned = [x["turned_ratio"] for x in sets]
        ideal = [x["turned_fixed_rig_max_error_mm"] / x["fixed_rig_max_error_mm"] for x in sets]
        rot = [x["error"]["c2Mc1"]["rotation_deg"] for x in sets]
        rot_fixed = [x["fixed_rig_c2Mc1_error"]["rotation_deg"] for x in sets]
        within = sum(r <= 1.5 for r in ratio)
        print(f"| {s} | {name} | {med(fixed):.4f} | {med(err):.4f} / {max(err):.4f} | {med(ratio):.2f} / {max(ratio):.2f} | {within} of {len(ratio)} | "
              f"{med(turned):.2f} / {max(turned):.2f} | {min(ideal):.2f}-{max(ideal):.2f} | {med(rot):.4f} / {med(rot_fixed):.4f} |")
PY

# Over LCM: the four nodes as processes (`asv launch`) in a network namespace of this script's own
# (loopback only; needs root), against the in-process runs above.
if [ "$(id -u)" -ne 0 ] || ! command -v ip > /dev/null; then
  echo; echo "(LCM part skipped: needs root and iproute2 for a network namespace)"; exit 0
fi
ns="asvbench$$"
trap 'ip netns del "$ns" 2> /dev/null || true; rm -rf "$work"' EXIT
ip netns add "$ns"
ip -n "$ns" link set lo up
ip -n "$ns" route add 224.0.0.0/4 dev lo
url='udpm://239.255.76.67:7667?ttl=0'
ip netns exec "$ns" "$asv" launch --lcm-url "$url" --config "$root/config/scenario/active.yaml" --until-converged --timeout 60 --json \
  > "$work/lcm_active.json" 2> /dev/null || true
ip netns exec "$ns" "$asv" launch --lcm-url "$url" --config "$root/config/scenario/conveyor_active.yaml" --timeout 60 --json \
  > "$work/lcm_conveyor_active.json" 2> /dev/null || true
python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
print()
print("| scenario | run | outcome | final TRUE error of the hand / tracking RMS (frames) |")
print("|---|---|---|---|")
for s in ("active", "conveyor_active"):
    sim = json.load(open(f"{work}/{s}/summary.json"))
    try:
        lcm = json.load(open(f"{work}/lcm_{s}.json"))
    except (OSError, ValueError):
        lcm = {"outcome": "no result"}
    if "tracking" in sim:
        t = sim["tracking"]
        print(f"| {s} | in-process | {'tracked' if t['tracked'] else 'lost'} | RMS {t['rms_translation_mm']:.2f} mm / {t['rms_rotation_deg']:.3f} deg ({t['frames']}) |")
        t = lcm.get("tracking")
        fig = f"RMS {t['rms_translation_mm']:.2f} mm / {t['rms_rotation_deg']:.3f} deg ({t['frames']})" if t else "-"
        print(f"| {s} | asv launch | {lcm['outcome']}{', tracked' if t and t['tracked'] else ''} | {fig} |")
    else:
        e = sim["final_true_error"]
        print(f"| {s} | in-process | {sim['iterations']} steps | {e['translation_mm']:.3f} mm / {e['rotation_deg']:.3f} deg |")
        e = lcm.get("final_true_error")
        fig = f"{e['translation_mm']:.3f} mm / {e['rotation_deg']:.3f} deg" if e else "-"
        print(f"| {s} | asv launch | {lcm['outcome']} | {fig} |")
PY
