"""coopmanip.dask.run_study on a real distributed.LocalCluster of two worker processes: the rows of
`coopmanip batch`, and no case lost when a worker dies midway."""

import os
import signal
import threading
import time

import pandas
import pytest
from distributed import Client, LocalCluster

import coopmanip.dask
from conftest import coopmanip as cli


def study_file(tmp_path, duration):
    scenario = coopmanip.default_scenario()
    path = tmp_path / f"study_{duration}.yaml"
    path.write_text(f"scenario: {scenario}\nduration: {duration}\n"
                    "parameters:\n  controller.kp: [20, 30, 45]\n  errors.object_mass: [1.0, 1.2]\n")
    return path


@pytest.fixture(scope="module")
def client():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=40) as cluster, Client(cluster) as c:
        yield c


def without_timing(table):
    return table.drop(columns=["wall_s"]).reset_index(drop=True)


def test_the_rows_are_those_of_coopmanip_batch(tmp_path, client):
    study = study_file(tmp_path, 0.6)
    cli("batch", study, "--jobs", 2, "--out", tmp_path / "batch")
    expected = pandas.read_csv(tmp_path / "batch" / "results.csv", keep_default_na=False, na_values=[""])
    table = coopmanip.dask.run_study(study, client, out=tmp_path / "dask")
    assert len(table) == 6
    assert list(table.columns) == list(expected.columns)
    pandas.testing.assert_frame_equal(without_timing(table), without_timing(expected))
    # The file it writes is the batch's, row for row (but the wall time).
    written = pandas.read_csv(tmp_path / "dask" / "results.csv", keep_default_na=False, na_values=[""])
    pandas.testing.assert_frame_equal(without_timing(written), without_timing(expected))
    assert set(table["status"]) == {"ok"}


def test_a_worker_killed_midway_loses_no_case(tmp_path, client):
    study = study_file(tmp_path, 12.0)
    cli("batch", study, "--jobs", 2, "--out", tmp_path / "batch")
    expected = pandas.read_csv(tmp_path / "batch" / "results.csv", keep_default_na=False, na_values=[""])
    pids = list(client.run(os.getpid).values())
    assert len(pids) == 2
    result = {}
    runner = threading.Thread(target=lambda: result.update(table=coopmanip.dask.run_study(
        study, client, out=tmp_path / "dask")))
    runner.start()
    # Once both workers are busy with a case, one of them dies.
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and sum(len(t) for t in client.processing().values()) < 2:
        time.sleep(0.05)
    time.sleep(0.3)
    assert runner.is_alive(), "the study ended before a worker could be killed"
    os.kill(pids[0], signal.SIGKILL)
    runner.join(timeout=300)
    assert not runner.is_alive()
    table = result["table"]
    assert len(table) == 6
    pandas.testing.assert_frame_equal(without_timing(table), without_timing(expected))


def test_a_bad_study_raises_before_anything_is_sent(tmp_path, client):
    bad = tmp_path / "bad.yaml"
    bad.write_text(f"scenario: {coopmanip.default_scenario()}\nduration: 1\nparameters:\n  controller.kp: [-1]\n")
    with pytest.raises(coopmanip.InputError, match=r"bad.yaml:4: parameters.controller.kp: expected"):
        coopmanip.dask.run_study(bad, client)
