"""Contract: a study mapped over a Dask cluster of two worker processes gives exactly
the serial result (docs/python.md runs the same code on a Slurm cluster)."""

import numpy as np
import pytest

import hydroservo as hs

distributed = pytest.importorskip("dask.distributed")


def _chunk(args):
    vs, h = args
    return hs.critical_many(vs, h, threads=1).x0_critical


def test_a_study_on_a_local_cluster_equals_the_serial_one():
    vs = np.geomspace(0.0152, 0.05, 40)
    h = 20e-6
    serial = hs.critical_many(vs, h).x0_critical
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        chunks = [(c, h) for c in np.array_split(vs, 8)]
        futures = client.map(_chunk, chunks)
        parts = client.gather(futures)
        workers = {w for ws in client.who_has(futures).values() for w in ws}
    assert len(workers) == 2  # both workers took part
    np.testing.assert_array_equal(np.concatenate(parts), serial)
