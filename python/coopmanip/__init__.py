"""coopmanip: cooperative manipulation with several arms, from Python.

    import coopmanip
    r = coopmanip.run(overrides={"controller.kp": 40}, duration=2)
    r.summary["cooperative_phase"]["tracking_max_m"], r.log["obj_x"]

    sim = coopmanip.Simulation()            # the default scenario; or a file and overrides
    sim.step(1000)                          # the GIL is released while it steps
    sim.state()["object.position"]
    sim.set("trajectory.amplitude", 0.05)   # a live setting, as the page and Redis set them

    g = coopmanip.GraspMatrix([[1, 0, 0], [-1, 0.5, 0], [-1, -0.5, 0]], reference=[0, 0, 0])
    f, m = g.solve([0, 0, 100, 0, 0, 0], tensions=[-5, -5, -5], moments=[0] * 9)

Everything here is a binding of the C++ library (docs/python.md); errors are InputError / GraspError (both
ValueError) with the library's one-line messages.
"""

import os as _os

from ._coopmanip import (GraspError, GraspMatrix, InputError, SimError, Simulation, Study, default_scenario,
                         mobility, read_log as _read_log, run_scenario, set_data_dir)

# Installed (cmake --install): the models and scenarios are in <prefix>/share/coopmanip, four folders up from
# <prefix>/lib/python3/dist-packages/coopmanip.
_installed = _os.path.normpath(_os.path.join(_os.path.dirname(__file__), *[_os.pardir] * 4, "share", "coopmanip"))
if _os.path.isdir(_os.path.join(_installed, "scenarios")):
    set_data_dir(_installed)

__all__ = ["run", "read_log", "RunResult", "Simulation", "GraspMatrix", "mobility", "Study", "InputError", "GraspError",
           "SimError", "default_scenario"]


class RunResult:
    """A finished run: `summary` (the dict summary.json holds) and `log` (the log's column name -> numpy array: the
    signals and the rate of run.log_signals and run.log_rate)."""

    def __init__(self, summary, columns, data):
        self.summary = summary
        self.columns = list(columns)
        self.data = data  # cycles x columns
        self.log = {name: data[:, i] for i, name in enumerate(self.columns)}

    def __repr__(self):
        return f"<coopmanip.RunResult {self.summary['scenario']}: {len(self.data)} cycles>"


def run(scenario=None, overrides=None, duration=None):
    """Runs a scenario (default: scenarios/two_puma_box.yaml) headless with these overrides ({path: value}, the
    paths of --set) for `duration` s (default: the scenario's)."""
    return RunResult(*run_scenario(scenario, dict(overrides or {}), duration))


def read_log(path):
    """A run's log file, log.csv or log.h5, read back: column name -> numpy array (the mode as its number:
    0 stabilising, 1 cooperative, 2 safe)."""
    columns, data = _read_log(str(path))
    return {name: data[:, i] for i, name in enumerate(columns)}
