"""Global dynamics of the two-legged passive walkers at C speed (issue #29): the basin of
attraction of a gait, the bifurcation diagram over the slope and where walking ends, all on the
generated C step map's threaded batch (rimless._batch), and the period-doubling cascade.

Every analysis is written against the protocol (`walker.gait`, the walker's `Params`) and the
batch step map; none asks which walker it has.
"""
from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from rimless import _batch, _tasks
from rimless._inputs import count, tolerance

__all__ = ["CONVERGES", "UNDECIDED", "Basin", "basin", "verdict_names"]

# A cell converges where its state comes within this distance (the largest coordinate's) of the
# gait's: far below any cell's size, far above the step map's rounding (1e-12 a step).
CONVERGENCE = 1e-6
# The verdicts that are not a failing step's status (those are the step map's codes, > 0).
CONVERGES = 0
UNDECIDED = -1
# Cells a task of a distributed basin holds (rimless._tasks: an executor's unit of work).
CHUNK_CELLS = 65_536


class Basin(NamedTuple):
    """A basin map: per cell, the `verdict` (CONVERGES; the status code of the step that fails,
    FALLS_FORWARD, FALLS_BACKWARD, ...; UNDECIDED where it walks `steps` steps without coming
    within CONVERGENCE of the gait; `verdict_names`) and `steps`, after how many steps it
    converged or fell; the `gait`; the basin's area `fraction` of the grid and its uncertainty
    `fraction_error` (half the cells on the basin's edge, over all cells); `boundary`, those cells."""

    verdict: np.ndarray
    steps: np.ndarray
    gait: Any
    fraction: float
    fraction_error: float
    boundary: np.ndarray


def verdict_names(walker: Any) -> dict[int, str]:
    """The basin's verdicts by code: CONVERGES, UNDECIDED and the step map's failing statuses."""
    names = {code: name for code, name in _batch.status_names(walker.name).items() if code != 0}
    return {CONVERGES: "CONVERGES", UNDECIDED: "UNDECIDED", **names}


def _basin_chunk(name: str, states: np.ndarray, p: np.ndarray, target: np.ndarray, steps: int,
                 closeness: float) -> tuple[np.ndarray, np.ndarray]:
    """The verdicts and step counts of one chunk of cells: one C batch step at a time over the
    cells still walking (each cell's steps are the same C calls whatever the chunking)."""
    n = states.shape[0]
    verdict = np.full(n, UNDECIDED, dtype=np.int32)
    taken = np.full(n, steps, dtype=np.int32)
    alive = np.arange(n)
    x = np.ascontiguousarray(states)
    for k in range(1, steps + 1):
        if alive.size == 0:
            break
        out = _batch.run(name, x, p, 1)
        failed = out.status != 0
        verdict[alive[failed]] = out.status[failed]
        taken[alive[failed]] = k
        near = ~failed & (np.max(np.abs(out.states - target), axis=1) < closeness)
        verdict[alive[near]] = CONVERGES
        taken[alive[near]] = k
        keep = ~failed & ~near
        alive, x = alive[keep], np.ascontiguousarray(out.states[keep])
    return verdict, taken


def basin(walker: Any, params: Any, grid: Any, *, steps: int = 200, gait: Any = None,
          closeness: float = CONVERGENCE, executor: Any = None) -> Basin:
    """The basin of attraction of a gait over a grid of states just after heelstrike.

    Parameters
    ----------
    walker : rimless walker
        A two-legged walker with a generated step map (rimless._batch).
    params : walker.Params or None
        The walker (None: its defaults).
    grid : array_like, shape (..., n_state)
        The cells' states just after heelstrike (e.g. the simplest walker on Schwab & Wisse's
        slice: theta, thd, phi = 2 theta, phid = (1 - cos 2 theta) thd).
    steps : int
        The steps a cell may take to converge, 1 to rimless._batch.MAX_STEPS.
    gait : rimless.Gait, str or None
        The gait (a Gait, a gait's name, or None: the walker's main gait at params).
    closeness : float
        A cell converges where its state comes this close to the gait's (CONVERGENCE).
    executor : None, or an executor with submit (concurrent.futures, dask.distributed.Client)
        None: here, on the library's threads; else chunks of CHUNK_CELLS cells there, the same bits.

    Returns
    -------
    Basin
    """
    name = walker.name
    steps = count("steps", steps, 1, _batch.MAX_STEPS)
    closeness = tolerance("closeness", closeness)
    executor = _tasks.executor_of(executor)
    p = _batch.param_vector(walker, params)
    if gait is None or isinstance(gait, str):
        gait = walker.gait(params, name=gait)
    target = np.asarray(gait.state, dtype=float)
    cells = np.asarray(grid, dtype=float)
    n_state = target.size
    if cells.ndim < 2 or cells.shape[-1] != n_state:
        raise ValueError(f"{name}: grid must have shape (..., {n_state}) (a state per cell), got {cells.shape}")
    shape = cells.shape[:-1]
    flat = np.ascontiguousarray(cells.reshape(-1, n_state))
    tasks = [(name, flat[i:i + CHUNK_CELLS], p, target, steps, closeness) for i in range(0, len(flat), CHUNK_CELLS)]
    parts = _tasks.run(executor, _basin_chunk, tasks, "basin", False)
    verdict = np.concatenate([v for v, _ in parts]).reshape(shape) if parts else np.empty(shape, np.int32)
    taken = np.concatenate([t for _, t in parts]).reshape(shape) if parts else np.empty(shape, np.int32)
    inside = verdict == CONVERGES
    boundary = _edge(inside)
    total = max(inside.size, 1)
    return Basin(verdict, taken, gait, float(inside.sum()) / total, 0.5 * float(boundary.sum()) / total, boundary)


def _edge(inside: np.ndarray) -> np.ndarray:
    """The cells of the basin with a neighbour along a grid axis that is not in it."""
    edge = np.zeros(inside.shape, dtype=bool)
    for axis in range(inside.ndim):
        if inside.shape[axis] < 2:
            continue
        a = [slice(None)] * inside.ndim
        b = [slice(None)] * inside.ndim
        a[axis], b[axis] = slice(1, None), slice(None, -1)
        differs = inside[tuple(a)] != inside[tuple(b)]
        edge[tuple(a)] |= differs & inside[tuple(a)]
        edge[tuple(b)] |= differs & inside[tuple(b)]
    return edge
