#!/usr/bin/env python3
"""The tables of docs/schemes.md: studies/schemes_<cell>.yaml run (coopmanip batch) and summarised, a row per
scheme and condition, a table per cell, and a headline table of every scheme on every cell.

    scripts/schemes.py [--bin build/bin/coopmanip] [--out results/schemes]
"""
import argparse
import csv
import os
import subprocess
import sys

CELLS = [("two_puma_box", "Two PUMAs, the box"),
         ("three_panda_table", "Three Pandas, the table"),
         ("four_arm_panel", "Two PUMAs and two Pandas, the panel")]
SCHEMES = ["augmented_object", "augmented_object_pseudo_inverse", "augmented_object_open_loop",
           "augmented_object_pseudo_inverse_open_loop", "decentralized", "leader_follower", "object_impedance",
           "object_impedance_virtual_linkage"]
LABEL = {"augmented_object": "augmented object, virtual linkage",
         "augmented_object_pseudo_inverse": "augmented object, G⁺",
         "augmented_object_open_loop": "augmented object, virtual linkage, no sensed loop",
         "augmented_object_pseudo_inverse_open_loop": "augmented object, G⁺, no sensed loop",
         "decentralized": "decentralized",
         "leader_follower": "leader–follower",
         "object_impedance": "object impedance, G⁺",
         "object_impedance_virtual_linkage": "object impedance, virtual linkage"}


def num(c, key, scale=1.0, digits=1):
    v = c.get(key, "")
    return "–" if v in ("", "null") else f"{scale * float(v):.{digits}f}"


def event(c):
    """How a case ended: 'held', or the safety event's kind ('dropped', 'joint_limit', ...) and when."""
    if c["status"] == "ok":
        return "held"
    parts = c["message"].split(": ")
    when = parts[0].replace("t = ", "").replace(" s", "")
    kind = parts[1] if len(parts) > 1 else c["status"]
    return f"{kind} at {float(when):.1f} s" if when.replace(".", "").isdigit() else kind


def detail(cases):
    out = ["| scheme | condition | outcome | tracking RMS / max, mm | orientation max, deg | "
           "internal force RMS, N: against asked / against zero | internal moment max, N m | friction use max | "
           "slip max, mm | peak joint torque, × limit |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for c in cases:
        out.append(f"| {LABEL[c['variant']]} | {c['condition']} | {event(c)} | "
                   f"{num(c, 'tracking_rms_m', 1e3)} / {num(c, 'tracking_max_m', 1e3)} | "
                   f"{num(c, 'orientation_max_deg', 1.0, 2)} | "
                   f"{num(c, 'tension_error_rms_N', 1.0, 2)} / {num(c, 'tension_meas_rms_N', 1.0, 2)} | "
                   f"{num(c, 'internal_moment_meas_max_Nm', 1.0, 3)} | "
                   f"{num(c, 'friction_use_max', 1.0, 2)} | {num(c, 'grasp_slip_max_m', 1e3, 2)} | "
                   f"{num(c, 'joint_torque_max_ratio', 1.0, 2)} |")
    return out


def headline(per_cell):
    out = ["| scheme | " + " | ".join(f"{title}: held / 5, nominal tracking RMS mm, internal force RMS error N"
                                     for _, title in CELLS) + " |",
           "|---|" + "---|" * len(CELLS)]
    for s in SCHEMES:
        cells = []
        for name, _ in CELLS:
            mine = [c for c in per_cell[name] if c["variant"] == s]
            held = sum(1 for c in mine if c["status"] == "ok")
            nominal = next(c for c in mine if c["condition"] == "nominal")
            cells.append(f"{held}, {num(nominal, 'tracking_rms_m', 1e3)}, {num(nominal, 'tension_error_rms_N', 1.0, 2)}"
                         if nominal["status"] == "ok" else f"{held}, {event(nominal)}")
        out.append(f"| {LABEL[s]} | " + " | ".join(cells) + " |")
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--bin", default="build/bin/coopmanip")
    p.add_argument("--out", default="results/schemes")
    a = p.parse_args()
    per_cell = {}
    for name, _ in CELLS:
        folder = os.path.join(a.out, name)
        r = subprocess.run([a.bin, "batch", f"studies/schemes_{name}.yaml", "--out", folder],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if r.returncode not in (0, 3):  # 3: some cases latched, which the tables report
            sys.exit(f"coopmanip batch failed ({r.returncode}): {r.stderr}")
        with open(os.path.join(folder, "results.csv"), newline="") as f:
            per_cell[name] = list(csv.DictReader(f))
    lines = headline(per_cell)
    for name, title in CELLS:
        lines += ["", f"{title}:", ""] + detail(per_cell[name])
    print("\n".join(lines))


if __name__ == "__main__":
    main()
