"""A study's cases on a Dask cluster: the same table as `coopmanip batch`.

    from distributed import Client
    import coopmanip.dask
    table = coopmanip.dask.run_study("studies/gain_sweep.yaml", Client("tcp://scheduler:8786"), out="results/gains")

Each case is one task (the study file is read again on the worker, which needs the same files at the same path);
a worker that dies takes no case with it: the scheduler runs its tasks again elsewhere.
"""

import functools
import os

import pandas

from . import Study


@functools.lru_cache(maxsize=8)
def _study(path):
    return Study(path)


def _run_case(path, index):
    return _study(path).run_case(index)


def run_study(study_path, client, out=None):
    """Maps the study's cases over `client`'s workers and returns results.csv as a pandas DataFrame (also written
    to `out`, default results/<study>). The rows are those `coopmanip batch` writes for the same study."""
    path = os.path.abspath(os.fspath(study_path))
    study = _study(path)  # checked here, before anything is sent
    futures = client.map(_run_case, [path] * len(study), range(len(study)), pure=False)
    results = client.gather(futures)
    csv = study.write_results(os.fspath(out or os.path.join("results", study.name)), results)
    return pandas.read_csv(csv, keep_default_na=False, na_values=[""])
