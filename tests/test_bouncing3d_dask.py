"""The 3D sweep on a dask.distributed cluster gives the same file as on local processes."""
import numpy as np
import pytest

from bouncing3d import io
from bouncing3d.run import RunConfig
from bouncing3d.sweep import default_executor, run_sweep

GAMMAS, SEEDS = [2.0, 3.0], range(2)


@pytest.mark.heavy
def test_dask_cluster_gives_the_local_sweep(tmp_path):
    distributed = pytest.importorskip("distributed")
    base = RunConfig(gamma=2.0, duration_s=0.5)
    local, dask = str(tmp_path / "local.h5"), str(tmp_path / "dask.h5")
    with default_executor(2) as ex:
        run_sweep(local, base, GAMMAS, SEEDS, rods_per_world=1, executor=ex, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        n = run_sweep(dask, base, GAMMAS, SEEDS, rods_per_world=1,
                      executor=client.get_executor(), progress=False)
    assert n == 4
    (_, a), (_, b) = io.read(local), io.read(dask)
    assert sorted(a) == sorted(b) == GAMMAS
    for g in GAMMAS:
        assert [r["seed"] for r in a[g]] == [r["seed"] for r in b[g]] == list(SEEDS)
        for ra, rb in zip(a[g], b[g]):
            assert len(ra["impact_t_s"]) > 5
            for k in io.DATASETS:
                assert np.array_equal(ra[k], rb[k]), (g, ra["seed"], k)
            assert ra["max_penetration_m"] == rb["max_penetration_m"]
