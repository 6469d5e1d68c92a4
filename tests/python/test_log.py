"""A run's log files from Python: log.h5 opened with h5py and pandas as robot-learning datasets are, and read
back by coopmanip.read_log the same as its log.csv; run() keeps the signals and the rate the log settings say."""

import h5py
import numpy
import pandas
import pytest

import coopmanip
from conftest import coopmanip as cli


def test_an_hdf5_log_opens_with_h5py_and_pandas_and_holds_the_csvs_values(tmp_path):
    csv, h5 = tmp_path / "csv", tmp_path / "h5"
    cli("run", "--headless", "--duration", 1.2, "--out", csv)
    cli("run", "--headless", "--duration", 1.2, "--log-format", "hdf5", "--out", h5)
    with h5py.File(h5 / "log.h5", "r") as f:
        table = f["log"]
        assert table.shape == (1200,)
        assert table.compression == "gzip" and table.shuffle
        assert h5py.check_enum_dtype(table.dtype["mode"]) == {"stabilising": 0, "cooperative": 1, "safe": 2,
                                                              "independent": 3}
        columns = list(table.attrs["columns"])
        units = dict(zip(columns, table.attrs["units"]))
        described = dict(zip(columns, table.attrs["descriptions"]))
        assert units["obj_x"] == "m" and units["f1_z"] == "N" and units["t"] == "s"
        assert "world" in described["obj_x"]
        assert "two_puma_box" == f.attrs["scenario"]
        assert "internal_tension: -15" in f.attrs["scenario_yaml"]
        assert f.attrs["scene_mjcf"].startswith("<")
        assert f.attrs["control_rate_hz"] == 1000
        frame = pandas.DataFrame(table[:])
    logged = pandas.read_csv(csv / "log.csv")
    assert list(frame.columns) == list(logged.columns) == columns
    modes = {0: "stabilising", 1: "cooperative", 2: "safe"}
    assert [modes[m] for m in frame["mode"]] == list(logged["mode"])
    numbers = [c for c in columns if c != "mode"]
    numpy.testing.assert_allclose(frame[numbers].to_numpy(dtype=float), logged[numbers].to_numpy(), rtol=2e-7,
                                  atol=1e-7)
    a, b = coopmanip.read_log(csv / "log.csv"), coopmanip.read_log(h5 / "log.h5")
    assert list(a) == list(b) == columns
    numpy.testing.assert_allclose(a["tension_meas"], b["tension_meas"], rtol=2e-7)
    numpy.testing.assert_array_equal(b["mode"], frame["mode"].to_numpy())


def test_run_keeps_the_chosen_signals_at_the_log_rate():
    every = coopmanip.run(duration=1)
    some = coopmanip.run(overrides={"run.log_rate": 50, "run.log_signals": ["obj_*", "member.*"]}, duration=1)
    assert some.columns == ["t", "obj_x", "obj_y", "obj_z", "obj_qw", "obj_qx", "obj_qy", "obj_qz",
                            "tension_cmd", "tension_meas", "tension_sensed"]
    assert len(some.data) == 50
    for column in some.columns:
        numpy.testing.assert_array_equal(some.log[column], every.log[column][::20])
    assert some.summary["control_steps"] == 1000 and some.summary["tracking_rms_m"] == every.summary["tracking_rms_m"]
    with pytest.raises(coopmanip.InputError, match="run.log_rate: expected a rate that divides"):
        coopmanip.run(overrides={"run.log_rate": 300}, duration=0.1)
