"""One rule for arguments everywhere (rimless._inputs): real numbers in, TypeError for other types,
GaitError("NONFINITE_INPUT") for overflow, ValueError for bad counts; CasADi failures are GaitErrors."""
from __future__ import annotations

import math

import numpy as np
import pytest

import rimless
from rimless import analytic, hybrid
from rimless.errors import PYTHON_REASONS

NOT_REAL = ["1.0", b"1", None, 1 + 2j, np.complex128(1), True, np.bool_(False), [1.0, "x"], object(), {}]
REAL = [1, 1.0, np.float32(1.0), np.float64(1.0), np.int64(1), np.uint8(1), np.array(1.0), np.array(1)]

# (callable of one argument x in the place of u0, the value it must give at x = 1)
ANALYTIC = [
    lambda x: analytic.qbar(x, 0.1), lambda x: analytic.eta(x, 0.1), lambda x: analytic.check(x, 0.1),
    lambda x: analytic.status(x, 0.1), lambda x: analytic.G(x), lambda x: analytic.F_min(x),
]
HYBRID = [lambda x: hybrid.step(1.3, x, 0.1), lambda x: hybrid.fixed_point(x, 0.1, model="linear"),
          lambda x: hybrid.simulate(1.3, x, 0.1, 1), lambda x: hybrid.paper_qbar(x, 0.1, steps=1)]


@pytest.mark.parametrize("bad", NOT_REAL, ids=lambda v: type(v).__name__)
@pytest.mark.parametrize("fn", ANALYTIC + HYBRID)
def test_values_that_are_not_real_numbers_are_type_errors(fn, bad):
    with pytest.raises(TypeError, match="must be a real number"):
        fn(bad)


@pytest.mark.parametrize("good", REAL, ids=lambda v: type(v).__name__)
def test_every_real_scalar_type_gives_the_float_answer(good):
    for fn in ANALYTIC:
        assert np.array_equal(np.asarray(fn(good)), np.asarray(fn(1.0)))
    assert rimless.Params(M=good) == rimless.Params(M=1.0)
    assert hybrid.step(1.3, good, 0.1) == hybrid.step(1.3, 1.0, 0.1)


@pytest.mark.parametrize("fn", ANALYTIC[:2] + ANALYTIC[4:] + HYBRID)
def test_overflow_is_a_nonfinite_input(fn):
    with pytest.raises(rimless.GaitError) as err:
        fn(10**400)
    assert err.value.reason == "NONFINITE_INPUT"


def test_overflow_inside_an_array_is_nan_with_its_status():
    values = analytic.qbar(np.array([10**400, 1], dtype=object), 0.1)
    assert math.isnan(values[0]) and values[1] == analytic.qbar(1.0, 0.1)
    assert list(analytic.check(np.array([-10**400, 1], dtype=object), 0.1)) == ["NONFINITE_INPUT", "OK"]


@pytest.mark.parametrize("call", [
    lambda: analytic.qbar(1.0, 0.1, params=0), lambda: hybrid.step(1.3, 1.0, 0.1, params=0),
    lambda: hybrid.fixed_point(1.0, 0.1, params={"M": 1}), lambda: rimless.Params(phi="0.1"),
])
def test_params_must_be_params(call):
    with pytest.raises(TypeError):
        call()


@pytest.mark.parametrize("call, match", [
    (lambda: hybrid.deadbeat_u0(0.9, max_iter=0), "max_iter"),
    (lambda: hybrid.deadbeat_u0(0.9, tol=0.0), "tol"),
    (lambda: hybrid.simulate(1.3, 1.0, 0.1, 10**9), "steps"),
    (lambda: hybrid.paper_qbar(1.0, 0.1, steps=0), "steps"),
    (lambda: analytic.set_num_threads(2**31), "2147483647"),
])
def test_counts_and_tolerances_are_validated(call, match):
    with pytest.raises(ValueError, match=match):
        call()
    with pytest.raises(TypeError):
        hybrid.simulate(1.3, 1.0, 0.1, 2.5)


@pytest.mark.parametrize("d0", [1e-14, -1e-9, 1e-300])
def test_an_unresolvable_initial_error_is_refused(d0):
    with pytest.raises(rimless.GaitError) as err:
        hybrid.paper_qbar(1.0, 0.1, d0=d0)
    assert err.value.reason == "INITIAL_ERROR_UNRESOLVED" and "resolves" in str(err.value)


@pytest.mark.parametrize("call, reason", [
    (lambda: hybrid.step(1.5, 1.0, 1000.0), "INTEGRATOR_FAILED"),
    (lambda: hybrid.fixed_point(1.0, 300.0, model="linear"), "SETTLING_TIME"),
    (lambda: hybrid.fixed_point(1.0, 1e300), "SETTLING_TIME"),
])
def test_casadi_failures_are_gait_errors(call, reason):
    with pytest.raises(rimless.GaitError) as err:
        call()
    assert err.value.reason == reason


def test_every_reason_is_in_the_one_vocabulary():
    """rimless.errors.reasons() (the C enum and PYTHON_REASONS) names every reason a GaitError of
    rimless may carry: every upper-case string in the package's source is a reason, a name of
    rimless.hybrid or rimless.design, one of the CLI's labels (rimless.cli.CLI_LABELS) or the
    unknown-code fallback."""
    import re
    from pathlib import Path

    from rimless import design
    source = "".join(p.read_text() for p in Path(rimless.__file__).parent.rglob("*.py"))
    literals = set(re.findall(r'"([A-Z][A-Z0-9_]{3,})"', source))
    from rimless.cli import CLI_LABELS
    names = set(dir(hybrid)) | set(dir(design)) | set(CLI_LABELS) | {"UNKNOWN"}
    # The names every public module declares in its __all__ (constants among them) are no reasons.
    import importlib
    import pkgutil
    modules = ["rimless", *(f"rimless.{m.name}" for m in pkgutil.iter_modules(rimless.__path__)
                            if m.name not in ("__main__", "_data"))]
    for module in modules:   # private modules' __all__ too (rimless._nstate's ROLES, ...)
        names |= set(getattr(importlib.import_module(module), "__all__", ()))
    assert len(literals - names) >= 20                      # the pattern does see the reasons
    assert literals - names <= set(rimless.errors.reasons())
    c_enum = set(analytic._STATUS_NAMES.values())
    assert set(rimless.errors.reasons()) - c_enum == set(PYTHON_REASONS) >= {"PARAMS_FILE", "GOAL_UNREACHED"}


def test_every_walkers_c_status_is_a_reason():
    """The statuses of every walker's generated C (its route's and step map's, from its manifest)
    are reasons of the one table, each with the meaning the table gives it where the table's is
    a Python reason: a route's status reaches the user as GaitError(reason)."""
    from rimless import _library
    table = rimless.errors.reasons()
    seen = 0
    for name in rimless.walkers():
        manifest = _library.manifest(name)
        route = manifest.get("generated_route") or {}
        records = [route, *route.get("variants", {}).values(), manifest.get("step_map_route") or {}]
        for status in (s for r in records for s in r.get("statuses", ())):
            seen += 1
            assert status["name"] in table, (name, status)
            if status["name"] in PYTHON_REASONS:
                assert status["message"] == table[status["name"]][1], (name, status)
    assert seen >= 20


def test_the_readme_table_of_reasons_is_the_one_table():
    """docs/usage.md (the guide) lists every reason with its code and meaning exactly as rimless.errors.reasons()."""
    import re
    from pathlib import Path
    readme = (Path(__file__).parents[1] / "docs" / "usage.md").read_text(encoding="utf-8")   # moved from README.md
    rows = re.findall(r"^\| `([A-Z0-9_]+)` \| (\d+|\(Python\)) \| (.+) \|$", readme, re.MULTILINE)
    table = {name: (None if code == "(Python)" else int(code), meaning) for name, code, meaning in rows}
    assert table == {n: (c, m.replace("|", "/")) for n, (c, m) in rimless.errors.reasons().items()}
