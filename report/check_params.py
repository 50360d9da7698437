"""`python -m report.check_params FILE`: the one gate of `make report`'s parameters.

It reads the file with rimless.load_experiment (format, types, the model's conditions, the
simulator's limits), then runs at the file's point what the report computes there first: the
analytic gait, and Eq. (51) of both simulated models with the file's d0 and steps. What it admits,
the report builds; what would fail later, it rejects here in one line, with exit status 2.
"""
import sys
from pathlib import Path

import rimless
from rimless import analytic, hybrid


def check(path: Path) -> None:
    """Raise GaitError where the report could not be built from the parameter file at `path`."""
    experiment = rimless.load_experiment(path)
    p, u0, t_set = experiment.params, experiment.u0, experiment.t_set
    analytic.qbar(u0, t_set, p)
    for model in hybrid.MODELS:
        hybrid.paper_qbar(u0, t_set, p, model, d0=experiment.initial_error, steps=experiment.steps)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print("usage: python -m report.check_params FILE.toml", file=sys.stderr)
        sys.exit(2)
    try:
        check(Path(sys.argv[1]))
    except rimless.GaitError as exc:
        where = "" if sys.argv[1] in str(exc) else f"{sys.argv[1]}: "
        print(f"error: {where}{exc} [{exc.reason}]", file=sys.stderr)
        sys.exit(2)
