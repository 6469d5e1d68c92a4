#!/usr/bin/env python3
"""The robustness table of docs/robustness.md: the reference friction grasp under each model error, with the
fixed internal forces open loop (the homework's) and with the sensed feedback (the reference scene's), the
optimal ones open loop and with the sensed internal force feedback, with the
joint disturbance observer too, and with a smooth start. Runs `coopmanip run --headless` per case (10 s each) and prints the
Markdown table. Usage: scripts/robustness.py [--bin build/bin/coopmanip] [--out DIR]"""

import argparse
import json
import pathlib
import subprocess
import sys
import tempfile

CASES = [
    ("nominal", []),
    ("mass ×1.3, COM +2 cm", ["errors.object_mass=1.3", "errors.object_com=[0,0.02,0]"]),
    ("μ ×0.6", ["errors.friction=0.6"]),
    ("arm mass ×0.85 on robot1", ["errors.arm_mass=[0.85,1]"]),
    ("joint friction 1 N m", ["errors.joint_friction=1"]),
    ("5 N push for 0.2 s at 3 s", ["disturbance.push.force=[0,5,0]", "disturbance.push.at=3",
                                   "disturbance.push.duration=0.2"]),
]
MODES = [("fixed −15 N", ["controller.internal_forces=fixed", "controller.internal_feedback=false"]),
         ("fixed −15 N + feedback", ["controller.internal_forces=fixed", "controller.internal_feedback=true"]),
         ("optimal", ["controller.internal_forces=optimal", "controller.internal_feedback=false"]),
         ("optimal + feedback", ["controller.internal_forces=optimal", "controller.internal_feedback=true"]),
         ("optimal + feedback + observer",
          ["controller.internal_forces=optimal", "controller.internal_feedback=true",
           "controller.disturbance_observer=true"]),
         ("optimal + feedback + observer, smooth start",
          ["controller.internal_forces=optimal", "controller.internal_feedback=true",
           "controller.disturbance_observer=true", "trajectory.ramp=1"])]


def num(v):
    return "–" if v is None else f"{v:.2f}"


def mm(v):
    return "–" if v is None else f"{1e3 * v:.2f}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bin", default="build/bin/coopmanip")
    parser.add_argument("--out", default=None, help="where the runs' results go (default: a temporary folder)")
    parser.add_argument("--only", default=None, help="run only the internal forces of this name (e.g. optimal)")
    parser.add_argument("--set", action="append", default=[], help="one more setting for every run (key=value)")
    args = parser.parse_args()
    if args.out:
        table(args, pathlib.Path(args.out))
    else:
        with tempfile.TemporaryDirectory(prefix="coopmanip-robustness-") as out:  # removed afterwards
            table(args, pathlib.Path(out))


def table(args, out):
    out.mkdir(parents=True, exist_ok=True)
    number = 0
    print("| case | internal forces | tracking RMS / max, mm (after 1 s) | tension error RMS, N (whole / after 1 s) | "
          "friction use max (after 1 s) | cycles over 0.7 | slip, mm | dropped |")
    print("|---|---|---|---|---|---|---|---|")
    for case, settings in CASES:
        for mode, mode_settings in MODES:
            number += 1
            if args.only and mode != args.only:
                continue
            folder = out / f"case-{number:02d}"
            command = [args.bin, "run", "--headless", "--out", str(folder)]
            for s in settings + mode_settings + args.set:
                command += ["--set", s]
            run = subprocess.run(command, capture_output=True, text=True)
            if run.returncode not in (0, 3):  # 3: the safety monitor latched, which the table shows
                sys.exit(f"{' '.join(command)} failed ({run.returncode}): {run.stderr.strip()}")
            j = json.loads((folder / "summary.json").read_text())
            phase = j["cooperative_phase"]
            drop = next((e["t"] for e in j["safety_events"] if e["kind"] == "dropped"), None)
            use = j["friction_use_max"]
            print(f"| {case} | {mode} | {mm(j['tracking_rms_m'])} / {mm(j['tracking_max_m'])} | "
                  f"{phase['tension_error_rms_N']:.2f} / {num(j['tension_error_rms_N'])} | {'–' if use is None else f'{use:.2f}'} | "
                  f"{phase['friction_over_margin_steps']} of {phase['steps']} | "
                  f"{mm(phase['grasp_slip_max_m'])} | {'no' if drop is None else f'at {drop:.2f} s'} |")
            sys.stdout.flush()


if __name__ == "__main__":
    main()
