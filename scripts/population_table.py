#!/usr/bin/env python3
"""The population table: figures of every run of a population and their distribution.

    population_table.py DATA_DIR RUNS_DIR [--seeds S1,S2,...] [--label TEXT] [--json FILE]

DATA_DIR/<seed>/ holds each rendered sequence (sequence.json, groundtruth.txt), RUNS_DIR/<seed>/
its run (stats.json, trajectory.txt, evaluation.json). Prints markdown: a row per sequence,
then the distribution. Definitions (docs/results.md, "Random population"):
- tracked %: frames tracked in the run's map (with an atlas, the main map: the one
  trajectory.txt holds) from the first tracked frame on, of all frames from there;
- longest loss: the longest stretch of untracked frames after initialization, seconds;
- a closed loop is true when the relative pose it measured between its two keyframes
  (stats.json's "keyframe_from_loop_keyframe", scaled to metres by the run's Sim(3) alignment
  to the truth) puts the loop keyframe's camera within 1 m and 5 deg of where the truth puts
  it (the other 188 loops of 192 threaded runs measured within 0.8 m and 1.1 deg; a Sim(3)
  1.37 m off between frames 0.26 m apart broke 2013's map, ATE 4.5 %); for runs whose
  stats.json lacks that pose, when the truth puts the two frames' cameras within max(1 m,
  min(3 m, 5 % of one lap)) of each other; a revisiting sequence has its loop closed
  when a true loop joins a frame of the revisit to one of the first visit; it is joined by
  tracking when, without such a loop, a keyframe of the revisit shares map points (stats.json's
  "keyframes") with one at least half a lap older within that distance;
- a relocalization is wrong when its pose is more than min(0.5 m, 5 % of the path) from the
  truth in the frame of the map where it landed: the frames tracked before the loss whose
  cameras the truth puts within 5 m of the relocalized one, and 1.5 s either side of the
  nearest of them, Sim(3)-aligned to the truth.
"""
import argparse
import json
import math
import os
import sys

import numpy as np


def tum_rows(path):
    """(timestamp rounded to the microsecond, [tx ty tz qx qy qz qw]) per line of a TUM file."""
    if not os.path.exists(path):
        return
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            v = [float(x) for x in line.split()]
            yield round(v[0], 6), v[1:8]


def read_tum(path):
    """Per timestamp, the camera centre of a TUM file."""
    return {t: np.array(v[0:3]) for t, v in tum_rows(path)}


def read_tum_poses(path):
    """Per timestamp, the camera centre and the rotation world_from_camera of a TUM file."""
    rows = list(tum_rows(path))
    return ({t: np.array(v[0:3]) for t, v in rows}, {t: rotation_of(v[3:7]) for t, v in rows})


def rotation_of(xyzw):
    x, y, z, w = np.array(xyzw) / np.linalg.norm(xyzw)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def loop_error(measured, a, b, ra, rb, scale):
    """(metres, degrees): how far the loop keyframe's camera (centre b, rotation rb, world
    from camera) is from where the loop's measured keyframe_from_loop_keyframe puts it,
    relative to the keyframe's camera (a, ra); `scale` takes map units to metres."""
    true_r = ra.T @ rb
    true_t = ra.T @ (b - a)
    r = rotation_of(measured["rotation_xyzw"])
    t = scale * np.array(measured["translation"])
    cos = (np.trace(r.T @ true_r) - 1.0) / 2.0
    return (float(np.linalg.norm(t - true_t)),
            math.degrees(math.acos(max(-1.0, min(1.0, cos)))))


def umeyama(src, dst):
    """s, R, t with dst ~ s R src + t (least squares)."""
    mu_s, mu_d = src.mean(0), dst.mean(0)
    xs, xd = src - mu_s, dst - mu_d
    cov = xd.T @ xs / len(src)
    u, d, vt = np.linalg.svd(cov)
    s_fix = np.eye(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        s_fix[2, 2] = -1
    r = u @ s_fix @ vt
    var = (xs ** 2).sum() / len(src)
    scale = np.trace(np.diag(d) @ s_fix) / var if var > 0 else 1.0
    return scale, r, mu_d - scale * r @ mu_s


def relocalization_error(i, ok, times, online, truth, fps):
    """Metres between relocalized frame i and the truth, in the frame of the track before the
    loss where frame i landed (see the module's docstring); None when it cannot be judged."""
    lost_at = next((k for k in range(i - 1, -1, -1) if not ok[k]), None)
    if lost_at is None or times[i] not in online or times[i] not in truth:
        return None
    before = [k for k in range(lost_at) if ok[k] and times[k] in online and times[k] in truth]
    if not before:
        return None
    here = truth[times[i]]
    dist = {k: np.linalg.norm(truth[times[k]] - here) for k in before}
    nearest = min(before, key=dist.get)
    near = set(k for k in before if dist[k] <= 5.0)
    near |= set(k for k in before if abs(k - nearest) <= 1.5 * fps)
    window = sorted(near)
    if len(window) < 8:
        return None
    src = np.array([online[times[k]] for k in window])
    dst = np.array([truth[times[k]] for k in window])
    s, r, t = umeyama(src, dst)
    return float(np.linalg.norm(s * r @ online[times[i]] + t - here))


def percentile(values, p):
    if not values:
        return float("nan")
    v = sorted(values)
    k = (len(v) - 1) * p / 100.0
    lo, hi = math.floor(k), math.ceil(k)
    return v[lo] + (v[hi] - v[lo]) * (k - lo)


def evaluate(data_dir, run_dir, before_final_ba=False):
    seq = json.load(open(os.path.join(data_dir, "sequence.json")))
    truth, rotations = read_tum_poses(os.path.join(data_dir, "groundtruth.txt"))
    row = {"seed": seq["seed"], "seq": seq}
    stats_path = os.path.join(run_dir, "stats.json")
    if not os.path.exists(stats_path):
        row["failed"] = True
        return row
    stats = json.load(open(stats_path))
    frames = stats["per_frame"]
    times = [round(f["t"], 6) for f in frames]
    # Tracked in the run's map: with an atlas, the main map (the one trajectory.txt holds);
    # frames of maps never merged into it do not count.
    main_map = stats.get("atlas", {}).get("main_map")
    ok = [f["state"] == "ok" and (main_map is None or f.get("map", main_map) == main_map)
          for f in frames]
    row["maps_left"] = stats.get("atlas", {}).get("maps_left", 1)
    row["maps_merged"] = stats.get("atlas", {}).get("maps_merged", 0)
    first = next((i for i, o in enumerate(ok) if o), None)
    fps = seq["fps"]
    if first is None:
        row.update(tracked=0.0, longest_loss_s=seq["duration_s"], init_s=float("nan"))
    else:
        after = ok[first:]
        row["tracked"] = 100.0 * sum(after) / len(after)
        row["init_s"] = first / fps
        longest = run = 0
        for o in after:
            run = 0 if o else run + 1
            longest = max(longest, run)
        row["longest_loss_s"] = longest / fps
    ev_path = os.path.join(run_dir, "evaluation.json")
    alignment_scale = None
    if os.path.exists(ev_path):
        ev = json.load(open(ev_path))
        alignment_scale = ev.get("alignment", {}).get("scale")
        row["ate_percent"] = ev.get("ate_rmse_percent_of_path")
        row["ate_m"] = ev.get("ate", {}).get("rmse")
        row["path_m"] = ev.get("path_length_m")
        before = stats.get("evaluation_before_final_bundle")
        if before_final_ba and before:
            row["ate_percent"] = before["ate_rmse_percent_of_path"]
            row["ate_m"] = before["ate_rmse_m"]
    lap_m = seq["speed_mps"] * seq["loop_time_s"]
    near = max(1.0, min(3.0, 0.05 * lap_m))
    by_index = {i: truth.get(t) for i, t in enumerate(times)}
    loops = stats.get("loop_closing", {}).get("loops", [])
    true_loops = false_loops = 0
    closed = False
    again = seq.get("revisit", {}).get("again_s", [1e9, 1e9])
    rotation_by_index = {i: rotations.get(t) for i, t in enumerate(times)}
    row["loop_errors"] = []
    for lp in loops:
        a, b = by_index.get(lp["frame"]), by_index.get(lp["loop_frame"])
        if a is None or b is None:
            continue
        ra, rb = rotation_by_index.get(lp["frame"]), rotation_by_index.get(lp["loop_frame"])
        measured = lp.get("keyframe_from_loop_keyframe")
        if measured and alignment_scale and ra is not None and rb is not None:
            metres, degrees = loop_error(measured, a, b, ra, rb, alignment_scale)
            row["loop_errors"].append((lp["frame"], lp["loop_frame"], metres, degrees))
            true_loop = metres <= 1.0 and degrees <= 5.0
        else:
            true_loop = np.linalg.norm(a - b) <= near
        if true_loop:
            true_loops += 1
            if lp["frame"] / fps >= again[0] - 1.0:
                closed = True
        else:
            false_loops += 1
    # A revisit tracking already joined to the map: a keyframe of the revisit shares map
    # points with one at least half a lap older whose camera the truth puts within `near`
    # (no loop is left to close there; loop detection skips covisible keyframes).
    def revisit_link(frame, other):
        a, b = by_index.get(frame), by_index.get(other)
        return (a is not None and b is not None and frame / fps >= again[0] - 1.0
                and (frame - other) / fps >= 0.5 * seq["loop_time_s"]
                and np.linalg.norm(a - b) <= near)
    joined = any(revisit_link(k["frame"], other)
                 for k in stats.get("keyframes", []) for other in k["linked_frames"])
    # A revisit is expected of a sequence rendered into it by 2 s at least (`synth --frames`
    # may cut a sequence short of its revisit).
    expected = seq["revisits"] and again[0] + 2.0 <= len(frames) / fps
    row.update(loops_expected=1 if expected else 0, loop_closed=closed,
               joined_by_tracking=joined and not closed,
               true_loops=true_loops, false_loops=false_loops)
    # Relocalizations, judged in the frame of the track before the loss.
    online = read_tum(os.path.join(run_dir, "trajectory_online.txt"))
    path_m = row.get("path_m") or 1.0
    wrong = relocs = 0
    for i, f in enumerate(frames):
        if f["event"] != "relocalized":
            continue
        relocs += 1
        err = relocalization_error(i, ok, times, online, truth, fps)
        if err is not None and err > min(0.5, 0.05 * path_m):
            wrong += 1
    row.update(relocalizations=relocs, wrong_relocalizations=wrong)
    totals = stats.get("totals", {})
    row["frame_ms"] = totals.get("median_frame_ms")
    row["cpu_ms"] = totals.get("cpu_ms_per_frame")
    return row


def fmt(v, digits=3):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    return f"{v:.{digits}f}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("data")
    ap.add_argument("runs")
    ap.add_argument("--label", default="")
    ap.add_argument("--seeds", help="comma-separated (default: every sequence in DATA_DIR)")
    ap.add_argument("--json", help="also write the rows here")
    ap.add_argument("--before-final-ba", action="store_true",
                    help="the ATE of the map before the run's final global BA "
                         "(stats.json's evaluation_before_final_bundle, where there is one)")
    a = ap.parse_args()
    seeds = ([int(x) for x in a.seeds.split(",") if x] if a.seeds else
             sorted(int(d) for d in os.listdir(a.data) if d.isdigit()))
    seeds = [s for s in seeds if os.path.exists(os.path.join(a.data, str(s), "sequence.json"))]
    rows = [evaluate(os.path.join(a.data, str(s)), os.path.join(a.runs, str(s)),
                     a.before_final_ba) for s in seeds]
    if a.json:
        with open(a.json, "w") as f:
            json.dump([{k: v for k, v in r.items() if k != "seq"} for r in rows], f, indent=1)
    if a.label:
        print(f"**{a.label}**\n")
    print("| seed | scene | mounting | pitch, roll ° | m/s | peak °/s | fps | s | effects | "
          "tracked % | longest loss s | ATE % of path | revisit | false loops | "
          "relocalized (wrong) | ms/frame |")
    print("|" + "---|" * 16)
    for r in rows:
        q = r["seq"]
        e = q["effects"]
        effects = ",".join(n for n, on in [
            ("wave", e["exposure_wave"] > 0), ("steps", len(e["gain_steps"]) > 0),
            ("gamma", e["gamma"] != 1), ("blur", e["motion_blur_samples"] > 1),
            ("rs", e["rolling_shutter_s"] > 0), ("jpeg", e["jpeg_quality"] > 0)] if on) or "-"
        if r.get("failed"):
            print(f"| {r['seed']} | {q['environment']} | {q['mounting']} | | | | | | {effects} | "
                  "run failed | | | | | | |")
            continue
        loop = (("closed" if r["loop_closed"] else "joined" if r["joined_by_tracking"] else "**no**")
                if r["loops_expected"] else "(none)")
        print(f"| {r['seed']} | {q['environment']} | {q['mounting']} | "
              f"{q['pitch_deg']:.0f}, {q['roll_deg']:.0f} | {q['speed_mps']:.1f} | "
              f"{q['peak_turn_rate_deg_s']:.0f} | {q['fps']:.0f} | {q['duration_s']:.0f} | {effects} | "
              f"{fmt(r['tracked'], 1)} | {fmt(r['longest_loss_s'], 1)} | {fmt(r.get('ate_percent'))} | "
              f"{loop} | {r['false_loops']} | {r['relocalizations']} ({r['wrong_relocalizations']}) | "
              f"{fmt(r.get('frame_ms'), 1)} |")
    done = [r for r in rows if not r.get("failed")]
    ate = [r["ate_percent"] for r in done if r.get("ate_percent") is not None]
    tracked = [r["tracked"] for r in done]
    expected = [r for r in done if r["loops_expected"]]
    print()
    print(f"{len(rows)} sequences ({len(rows) - len(done)} runs failed): "
          f"tracked % median {fmt(percentile(tracked, 50), 1)}, worst {fmt(min(tracked, default=float('nan')), 1)}, "
          f"{sum(t >= 99.0 for t in tracked)} of {len(done)} at >= 99 %; "
          f"lost > 1 s in {sum(r['longest_loss_s'] > 1.0 for r in done)}; "
          f"ATE % of path median {fmt(percentile(ate, 50))}, p90 {fmt(percentile(ate, 90))}, "
          f"worst {fmt(max(ate, default=float('nan')))}; "
          f"revisits joined {sum(r['loop_closed'] or r['joined_by_tracking'] for r in expected)} "
          f"of {len(expected)} (loop closed {sum(r['loop_closed'] for r in expected)}, "
          f"joined by tracking {sum(r['joined_by_tracking'] for r in expected)}); "
          f"false loops {sum(r['false_loops'] for r in done)}; "
          f"relocalizations {sum(r['relocalizations'] for r in done)} "
          f"(wrong {sum(r['wrong_relocalizations'] for r in done)}); "
          f"maps merged {sum(r.get('maps_merged', 0) for r in done)}, runs ending with more than "
          f"one map {sum(r.get('maps_left', 1) > 1 for r in done)}; "
          f"median ms/frame {fmt(percentile([r['frame_ms'] for r in done if r.get('frame_ms')], 50), 1)}.")


if __name__ == "__main__":
    sys.exit(main())
