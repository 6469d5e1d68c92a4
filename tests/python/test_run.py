"""coopmanip.run and coopmanip.Simulation against the command line and each other, on the real simulation."""

import json
import threading
import time

import numpy
import pandas
import pytest

import coopmanip
from conftest import coopmanip as cli

TIMING = {"wall_s", "realtime_factor"}  # what depends on the machine, not on the run


def test_run_gives_the_summary_the_command_line_writes(tmp_path):
    overrides = {"controller.kp": 40, "controller.internal_forces": "optimal", "errors.arm_mass": [0.9, 1.0]}
    r = coopmanip.run(overrides=overrides, duration=1.5)
    cli("run", "--headless", "--duration", 1.5, "--out", tmp_path, "--set", "controller.kp=40",
        "--set", "controller.internal_forces=optimal", "--set", "errors.arm_mass=[0.9, 1.0]")
    expected = json.loads((tmp_path / "summary.json").read_text())
    assert {k: v for k, v in r.summary.items() if k not in TIMING} == \
        {k: v for k, v in expected.items() if k not in TIMING}
    assert r.summary["control_steps"] == 1500
    header = (tmp_path / "log.csv").read_text().splitlines()[0].split(",")
    assert r.columns == header
    assert len(r.log["t"]) == 1500
    logged = pandas.read_csv(tmp_path / "log.csv")
    modes = {0: "stabilising", 1: "cooperative", 2: "safe"}
    assert [modes[m] for m in r.log["mode"]] == list(logged["mode"])
    # log.csv holds its numbers to the digits it prints; the arrays hold the doubles themselves.
    numbers = [c for c in r.columns if c != "mode"]
    numpy.testing.assert_allclose(numpy.column_stack([r.log[c] for c in numbers]), logged[numbers].to_numpy(),
                                  rtol=1e-6, atol=1e-9)


def test_a_simulation_stepped_a_thousand_times_is_the_one_second_run():
    whole = coopmanip.run(duration=1)
    sim = coopmanip.Simulation()
    rows = []
    for _ in range(1000):
        sim.step()
        rows.append([sim.row()[c] for c in sim.columns])
    assert sim.columns == whole.columns
    numpy.testing.assert_array_equal(numpy.array(rows), whole.data)
    state = sim.state()
    assert state["time"] == whole.log["t"][-1]  # a cycle's record is stamped with its start
    numpy.testing.assert_array_equal(state["object.position"], whole.data[-1, [whole.columns.index(c)
                                                                              for c in ("obj_x", "obj_y", "obj_z")]])
    assert len(state["arm.torque"]) == len(sim.arms) == 2
    sim.reset()
    assert sim.cycles == 0 and sim.time == 0.0


def test_a_live_setting_changes_the_run_from_then_on():
    a, b = coopmanip.Simulation(), coopmanip.Simulation()
    a.step(500)
    b.step(500)
    b.set("trajectory.amplitude", 0.0)
    a.step(500)
    b.step(500)
    assert not numpy.array_equal(a.state()["object.desired_position"], b.state()["object.desired_position"])
    with pytest.raises(coopmanip.InputError, match="trajectory.amplitude: expected"):
        b.set("trajectory.amplitude", "far")
    with pytest.raises(coopmanip.InputError, match="controller.kp: cannot change while running"):
        b.set("controller.kp", 10)  # not a live setting


def test_stepping_releases_the_interpreter_to_other_threads():
    sim = coopmanip.Simulation(overrides={"controller.internal_forces": "optimal"})
    started, done = threading.Event(), threading.Event()

    def stepping():
        started.set()
        t0 = time.perf_counter()
        sim.step(8000)
        stepping.wall = time.perf_counter() - t0
        done.set()

    worker = threading.Thread(target=stepping)
    worker.start()
    started.wait()
    last, longest = time.perf_counter(), 0.0
    while not done.is_set():  # this thread runs Python meanwhile only if step() let go of the GIL
        now = time.perf_counter()
        longest, last = max(longest, now - last), now
    worker.join()
    assert sim.cycles == 8000
    assert longest < 0.5 * stepping.wall, f"this thread stood still {longest:.3f} s of the {stepping.wall:.3f} s step"


def test_bad_input_raises_the_one_line_errors():
    with pytest.raises(coopmanip.InputError, match=r"controller\.kpp: unknown setting"):
        coopmanip.run(overrides={"controller.kpp": 1}, duration=0.1)
    with pytest.raises(coopmanip.InputError, match="cannot read the scenario file"):
        coopmanip.Simulation("no/such/scenario.yaml")
    with pytest.raises(coopmanip.InputError, match="duration: expected a number of seconds > 0"):
        coopmanip.run(duration=-1)
    with pytest.raises(ValueError):  # InputError is a ValueError
        coopmanip.run(overrides={"contact.friction": [1, 2]}, duration=0.1)
