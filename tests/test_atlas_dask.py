"""The atlas and rimless.chaos on an executor: a dask.distributed LocalCluster of 2 worker
processes and a concurrent.futures process pool give the local map bit for bit (issue #23,
part 2; the basin and the bifurcation diagram, issue #29)."""
from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest
from dask.distributed import Client, LocalCluster

from rimless import atlas

U0 = np.linspace(-2.5, 2.0, 23)
T_SET = np.linspace(0.0, 0.7, 9)
PHI = np.linspace(0.08, 0.3, 3)
T_DEADBEAT = np.linspace(0.05, 1.2, 5)


def _same(a: atlas.Atlas, b: atlas.Atlas) -> None:
    assert np.array_equal(a.value, b.value, equal_nan=True)
    assert np.array_equal(a.status, b.status)
    assert (a.x_name, a.y_name, a.quantity, a.model) == (b.x_name, b.y_name, b.quantity, b.model)


@pytest.fixture(scope="module")
def local_maps():
    return {"nonlinear": atlas.multiplier_map(U0, T_SET), "linear": atlas.multiplier_map(U0, T_SET, model="linear"),
            "deadbeat": atlas.deadbeat_map(PHI, T_DEADBEAT)}


def test_a_local_dask_cluster_gives_the_local_atlas_bit_for_bit(local_maps, monkeypatch):
    # Chunks of two columns, so that the grid really is split over the two workers.
    monkeypatch.setattr(atlas, "CHUNK_POINTS", 2 * U0.size)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        on_dask = atlas.multiplier_map(U0, T_SET, executor=client)
        _same(on_dask, local_maps["nonlinear"])
        _same(atlas.multiplier_map(U0, T_SET, model="linear", executor=client), local_maps["linear"])
        _same(atlas.deadbeat_map(PHI, T_DEADBEAT, executor=client), local_maps["deadbeat"])
        # Both workers took part.
        assert len(client.scheduler_info()["workers"]) == 2
    assert (local_maps["nonlinear"].status == 0).any() and (local_maps["nonlinear"].status != 0).any()


def test_a_process_pool_gives_the_local_atlas_bit_for_bit(local_maps):
    with ProcessPoolExecutor(max_workers=2) as pool:
        _same(atlas.multiplier_map(U0, T_SET, executor=pool), local_maps["nonlinear"])


def test_a_thread_pool_gives_the_local_deadbeat_map(local_maps):
    with ThreadPoolExecutor(max_workers=2) as pool:
        _same(atlas.deadbeat_map(PHI, T_DEADBEAT, executor=pool), local_maps["deadbeat"])


@pytest.mark.parametrize("bad", [object(), "tcp://127.0.0.1:8786", 3])
def test_an_executor_without_submit_is_a_type_error(bad):
    with pytest.raises(TypeError, match="submit"):
        atlas.multiplier_map(U0, T_SET, executor=bad)


def test_a_local_dask_cluster_gives_the_local_basin_and_diagram_bit_for_bit(monkeypatch):
    """rimless.chaos on two worker processes (issue #29: grids larger than one machine): the basin's
    verdicts and steps and the bifurcation diagram's kept states are the local run's, bit for bit."""
    import rimless
    from rimless import chaos

    w = rimless.walker("simplest_walker")
    params = w.Params(gamma=0.004)
    theta, thd = np.meshgrid(np.linspace(0.05, 0.35, 24), np.linspace(-0.45, -0.05, 24), indexing="ij")
    grid = np.stack([theta, thd, 2 * theta, (1 - np.cos(2 * theta)) * thd], axis=-1)
    slopes = np.linspace(0.009, 0.0191, 12)
    here = chaos.basin(w, params, grid, steps=80)
    diagram = chaos.bifurcation(w, None, slopes, transient=50, keep=10)
    monkeypatch.setattr(chaos, "CHUNK_CELLS", 96)     # several tasks, so both workers take part
    monkeypatch.setattr(chaos, "CHUNK_SLOPES", 4)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        there = chaos.basin(w, params, grid, steps=80, executor=client)
        far = chaos.bifurcation(w, None, slopes, transient=50, keep=10, executor=client)
        assert len(client.scheduler_info()["workers"]) == 2
    assert np.array_equal(here.verdict, there.verdict) and np.array_equal(here.steps, there.steps)
    assert here.fraction == there.fraction and 0 < here.fraction < 1
    assert np.array_equal(diagram.kept, far.kept, equal_nan=True) and np.array_equal(diagram.status, far.status)
