#!/usr/bin/env python3
"""The pick and place table of docs/robustness.md: studies/pick_place_robustness.yaml run (coopmanip batch) and
summarised, one row per internal force setting: the success rate, the placement error and touch-down force over
the cases that succeeded, and how the others failed.

    scripts/pick_place_robustness.py [--bin build/bin/coopmanip] [--out results/pick_place_robustness]
"""
import argparse
import csv
import os
import statistics
import subprocess
import sys


def rows(results):
    with open(results, newline="") as f:
        cases = list(csv.DictReader(f))
    out = ["| internal forces | success | placement error, mm (median / max) | placement error, deg (max) | "
           "touch-down, × the weight (max) | failures |",
           "|---|---|---|---|---|---|"]
    for mode in ("optimal", "fixed"):
        mine = [c for c in cases if c["controller.internal_forces"] == mode]
        ok = [c for c in mine if c["task.success"] == "true"]
        mm = [float(c["task.placement_error_mm"]) for c in ok]
        deg = [float(c["task.placement_error_deg"]) for c in ok]
        touch = [float(c["task.touchdown_force_N"]) / float(c["task.object_weight_N"]) for c in ok]
        failed = {}
        for c in mine:
            if c["task.success"] == "true":
                continue
            why = c["message"].split(": ")[1] if c["message"] else "not placed"
            key = f"{why} in {c['task.last_phase']}"
            failed[key] = failed.get(key, 0) + 1
        label = "optimal + sensed loops" if mode == "optimal" else "fixed −15 N + sensed loops"
        fails = ", ".join(f"{n} {k}" for k, n in sorted(failed.items())) or "none"
        out.append(f"| {label} | {len(ok)} of {len(mine)} ({100 * len(ok) / len(mine):.0f} %) | "
                   f"{statistics.median(mm):.2f} / {max(mm):.2f} | {max(deg):.2f} | {max(touch):.2f} | {fails} |")
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--bin", default="build/bin/coopmanip")
    p.add_argument("--out", default="results/pick_place_robustness")
    a = p.parse_args()
    r = subprocess.run([a.bin, "batch", "studies/pick_place_robustness.yaml", "--out", a.out],
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if r.returncode not in (0, 3):  # 3: some cases latched, which the table reports
        sys.exit(f"coopmanip batch failed ({r.returncode}): {r.stderr}")
    print("\n".join(rows(os.path.join(a.out, "results.csv"))))


if __name__ == "__main__":
    main()
