#!/usr/bin/env python3
"""Checks one soak run (scripts/soak.sh): log rows = cycles, no safety event, resident memory flat within 1 MB
after SETTLE seconds of wall time, and the first and last WINDOW seconds of sim time (cooperative, after its
first second) alike: tracking RMS no more than 10% + 0.05 mm worse, tension mean within 0.05 N, tension std no
more than 25% + 0.02 N larger (a grasp that settles into a steadier hold has not degraded). Prints one line of figures; exits 1 when a check fails.

    soak_check.py RUN_DIR RSS_FILE --duration S --window S --settle S --name NAME
"""
import argparse
import json
import math
import subprocess
import sys


def stretch_stats(log, lo, hi):
    """Tracking RMS (m) and member 1's tension mean and std (N) over sim time [lo, hi), from log.csv by column
    name (awk does the reading: an hour's log is some 3 GB)."""
    header = open(log).readline().strip().split(",")
    col = {name: i + 1 for i, name in enumerate(header)}
    tension = "tension_meas" if "tension_meas" in col else "tension_meas_1"
    prog = (f'NR > 1 && $2 == "cooperative" && $1 >= {lo} && $1 < {hi} '
            f'{{ dx = $${col["obj_x"]} - $${col["des_x"]}; dy = $${col["obj_y"]} - $${col["des_y"]}; '
            f'dz = $${col["obj_z"]} - $${col["des_z"]}; e += dx*dx + dy*dy + dz*dz; '
            f't = $${col[tension]}; s += t; ss += t*t; n++ }} '
            'END { if (n > 0) printf "%d %.12g %.12g %.12g\\n", n, e, s, ss; else print 0, 0, 0, 0 }')
    prog = prog.replace("$$", "$")
    out = subprocess.run(["awk", "-F,", prog, log], check=True, capture_output=True, text=True).stdout.split()
    n, e, s, ss = int(out[0]), float(out[1]), float(out[2]), float(out[3])
    if n == 0:
        return None
    mean = s / n
    return math.sqrt(e / n), mean, math.sqrt(max(ss / n - mean * mean, 0.0)), n


def main():
    a = argparse.ArgumentParser()
    a.add_argument("run")
    a.add_argument("rss")
    a.add_argument("--duration", type=float, required=True)
    a.add_argument("--window", type=float, required=True)
    a.add_argument("--settle", type=float, required=True)
    a.add_argument("--name", required=True)
    o = a.parse_args()
    summary = json.load(open(f"{o.run}/summary.json"))
    problems = []
    rows = int(subprocess.run(["wc", "-l", f"{o.run}/log.csv"], check=True, capture_output=True,
                              text=True).stdout.split()[0]) - 1
    if rows != summary["control_steps"]:
        problems.append(f"log rows {rows} != cycles {summary['control_steps']}")
    if summary["control_steps"] != round(o.duration * 1000):
        problems.append(f"{summary['control_steps']} cycles for {o.duration} s")
    if summary["safety_events"]:
        problems.append(f"safety event: {summary['safety_events'][0]['message']}")
    samples = [tuple(map(float, line.split())) for line in open(o.rss) if line.strip()]
    settle = min(o.settle, samples[-1][0] * 0.75) if samples else 0.0
    after = [kb for t, kb in samples if t >= settle]
    rss_growth = (max(after) - after[0]) / 1024 if after else float("nan")
    if not after or rss_growth > 1.0:
        problems.append(f"resident memory grew {rss_growth:.2f} MB after {settle:.0f} s")
    start = summary["cooperative_start_s"] + 1.0
    first = stretch_stats(f"{o.run}/log.csv", start, start + o.window)
    last = stretch_stats(f"{o.run}/log.csv", o.duration - o.window, o.duration)
    if first is None or last is None:
        problems.append(f"no cooperative cycles in the {'first' if first is None else 'last'} {o.window:.0f} s")
    else:
        # Tracking and the tension's spread may only get no worse: a grasp that settles into a steadier hold
        # (the homework's -15 N slides its pads in its first seconds, then holds) has not degraded. The
        # tension's mean must stay where it was either way.
        if last[0] - first[0] > 0.1 * first[0] + 5e-5:
            problems.append(f"tracking RMS {1e3 * first[0]:.3f} mm first, {1e3 * last[0]:.3f} mm last")
        if abs(first[1] - last[1]) > 0.05:
            problems.append(f"tension mean {first[1]:.3f} N first, {last[1]:.3f} N last")
        if last[2] - first[2] > 0.25 * first[2] + 0.02:
            problems.append(f"tension std {first[2]:.3f} N first, {last[2]:.3f} N last")

    def stretch(name, st):
        if st is None:
            return f"{name} {o.window:.0f} s: not cooperative"
        return f"{name} {o.window:.0f} s: {1e3 * st[0]:.3f} mm RMS, tension {st[1]:.3f} +- {st[2]:.3f} N"

    print(f"soak {o.name} ({summary['grasp_type']}): {rows} rows = cycles, {len(summary['safety_events'])} "
          f"safety events, RSS {after[0] / 1024 if after else float('nan'):.1f} MB after {settle:.0f} s of wall, "
          f"grew {rss_growth:.2f} MB to the end ({samples[-1][0]:.0f} s); {stretch('first', first)}; "
          f"{stretch('last', last)}; {summary['realtime_factor']:.1f}x real time")
    if problems:
        print("soak: " + "; ".join(problems), file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
