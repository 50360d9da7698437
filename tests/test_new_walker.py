"""A new walker is one folder: the compass gait with a torsional hip spring, added to a copy of the
repository as a user would add it (issue #26, item 7; docs/walkers.md, "Adding a walker").

The folder is tests/data/walkers/compass_hip_spring/ (walker.toml, derivation/, spec.py,
reference.py, drawing.toml): the compass gait's folder with its name, C prefix and module paths
changed, the linearised variant dropped, and the spring's energy k/2 (theta_st - theta_sw)^2 added
to V (k >= 0 [N m/rad], rest angle 0, default 0). Its derivation holds only its point masses, its
energies and its guard; the equations of motion, the impact and the heelstrike test are the
derivation base's (derivations/lagrangian.py).

The pipeline test copies the checkout (as a fresh clone would hold it), writes the folder into
walkers/, runs `make regen WALKER=compass_hip_spring`, `make codegen` (the wheel's umbrella
header rimless.h includes every walker's route header, so a new walker makes the wheel's codegen
stale, and only that) and `make lib` there, then in that copy's own venv checks:
- at k = 0 the new walker's gait equals compass_gait's to 1e-12 in state and period;
- at k = 2 and 10 N m/rad it agrees with verify/two_legged_scipy.py's CompassGait(k=...), typed by
  hand from the equations, to 1e-9 in state, period and eigenvalues;
- tests/test_walker_references.py, unedited, finds the new walker and passes for it, and the docs
  build's docs/walker_pages.py writes its page and figure from the folder;
- no file outside walkers/compass_hip_spring/ and generated/compass_hip_spring/ changed but the
  wheel's rimless.h and its manifest (git status in the copy).
Measured on the shared 2-core machine: 326 s (regen 148 s with the venv from requirements.lock,
codegen of the wheel 89 s, the C library 76 s, the checks 7 s).
"""
from __future__ import annotations

import ast
import json
import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from verify import two_legged_scipy as scipy_model

NAME = "compass_hip_spring"
TEMPLATE = Path(__file__).resolve().parent / "data" / "walkers" / NAME
# k = 0 is the compass gait itself: the two walkers' generated routes differ only by the spring's
# terms, which vanish there (k times a finite number), so the gaits agree to rounding (measured
# 1e-15); 1e-12 leaves no room for a wrong term.
SAME_WALKER = 1e-12
# Against the SciPy model, DOP853 at rtol 1e-13 (tests/test_walker_references.py's TOLERANCE):
# both sides reach about 1e-12; a lost or wrong spring term moves the gait at the percent level.
REFERENCE = 1e-9
STIFFNESSES = (2.0, 10.0)
# Which modules the independent side must not import: the pipeline and what it generates.
PIPELINE_PACKAGES = ("rimless", "derivations", "walkers", "codegen")

# Run in the copy's venv: the gaits as JSON (state, period, eigenvalues as [re, im]).
_PROBE = """
import json, sys
import rimless
def record(g):
    return {"state": list(g.state), "period": g.period, "stable": g.stable,
            "eigenvalues": [[complex(e).real, complex(e).imag] for e in g.eigenvalues]}
spring = rimless.walker("compass_hip_spring")
out = {"walkers": list(rimless.walkers()), "parameters": [dict(p) for p in spring.parameters],
       "compass_gait": record(rimless.walker("compass_gait").gait()), "k": {}}
for k in (0.0, *json.loads(sys.argv[1])):
    out["k"][repr(k)] = record(spring.gait(spring.Params(k=k)))
try:
    spring.Params(k=-1.0)
    out["negative_k"] = "accepted"
except rimless.GaitError as exc:
    out["negative_k"] = exc.reason + ": " + str(exc)
print(json.dumps(out))
"""


def _imports(path: Path) -> set[str]:
    """The top-level packages a source file imports."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names}
    names |= {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom) and node.module}
    return {name.split(".")[0] for name in names}


def test_the_independent_model_imports_nothing_of_the_pipeline(root):
    """verify/two_legged_scipy.py (the hip spring's reference) and the folder's reference.py read
    nothing of rimless, derivations, walkers or codegen: the reference is typed from the equations."""
    model = _imports(root / "verify" / "two_legged_scipy.py")
    assert not model & set(PIPELINE_PACKAGES), sorted(model)
    reference = _imports(TEMPLATE / "reference.py")
    assert "verify" in reference and not reference & set(PIPELINE_PACKAGES), sorted(reference)


def test_the_reference_spring_is_zero_by_default_and_refuses_a_negative_stiffness():
    """k = 0 (the default) is Goswami's compass gait bit for bit; k > 0 changes the gait; k < 0 is refused."""
    guess = scipy_model.COMPASS_DEFAULT_GUESS
    plain = scipy_model.fixed_point(scipy_model.CompassGait(), guess)
    assert plain.period == scipy_model.fixed_point(scipy_model.CompassGait(k=0.0), guess).period
    assert abs(plain.period - 0.7343463912) < 1e-9
    stiff = scipy_model.fixed_point(scipy_model.CompassGait(k=10.0), guess)
    assert stiff.period < plain.period - 0.05   # the spring pulls the swing leg through faster
    # The spring's energy: k/2 (theta_st - theta_sw)^2 on top of gravity's.
    x = np.array([0.1, -0.2, 0.3, 0.4])
    assert scipy_model.CompassGait(k=4.0).energy(x) - scipy_model.CompassGait().energy(x) == pytest.approx(2.0 * 0.09)
    with pytest.raises(ValueError, match="k >= 0"):
        scipy_model.CompassGait(k=-1.0)


def _run(args: list[str], cwd: Path, env: dict[str, str], log: list[str], label: str = "") -> subprocess.CompletedProcess:
    start = time.monotonic()
    proc = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True, check=False)
    log.append(f"{label or ' '.join(args)}: {time.monotonic() - start:.0f} s")
    assert proc.returncode == 0, f"{' '.join(args)} failed in the copy:\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}"
    return proc


def _python_blocks(text: str) -> list[str]:
    """The fenced ```python blocks of a Markdown page."""
    return re.findall(r"^```python\n(.*?)^```", text, re.MULTILINE | re.DOTALL)


def _git(dest: Path, *args: str) -> str:
    return subprocess.run(["git", "-c", "user.name=test", "-c", "user.email=test@invalid", *args], cwd=dest,
                          capture_output=True, text=True, check=True).stdout


def _closest_distance(found, reference) -> float:
    """The largest distance from an eigenvalue of one set to the closest of the other, both ways."""
    found, reference = np.asarray(found, complex), np.asarray(reference, complex)
    return float(max(max(np.min(np.abs(found - r)) for r in reference), max(np.min(np.abs(reference - f)) for f in found)))


@pytest.mark.pipeline
def test_a_hip_spring_walker_from_a_folder_alone(root, tmp_path, copy_checkout):
    log: list[str] = []
    start = time.monotonic()
    dest = copy_checkout(root, tmp_path / "repo")
    _git(dest, "init", "-q")
    _git(dest, "add", "-A")
    _git(dest, "commit", "-q", "-m", "the checkout as copied")
    log.append(f"the copy and its git baseline: {time.monotonic() - start:.0f} s")
    assert not (dest / "walkers" / NAME).exists()
    # The user's step: the folder, written into walkers/ (here from the template the docs show).
    shutil.copytree(TEMPLATE, dest / "walkers" / NAME, ignore=shutil.ignore_patterns("__pycache__"))
    # The copy builds its own venv from requirements.lock, as a fresh clone does.
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH", "MAKEFLAGS", "MFLAGS")}

    _run(["make", "--no-print-directory", "regen", f"WALKER={NAME}"], dest, env, log)
    for stage in ("derive", "codegen"):
        fresh = subprocess.run([str(dest / ".venv" / "bin" / "python"), "-m", "pipeline.freshness", "fresh", stage, NAME],
                               cwd=dest, env=env, check=False)
        assert fresh.returncode == 0, f"{stage} of {NAME} is stale right after make regen"
    # The new walker's table is an input of the wheel's codegen (its rimless.h includes every
    # route header), so that stage alone is stale now: make codegen regenerates it and no other.
    warning = subprocess.run([str(dest / ".venv" / "bin" / "python"), "-m", "pipeline.freshness", "warn"], cwd=dest,
                             env=env, capture_output=True, text=True, check=True).stderr.splitlines()
    assert len(warning) == 1 and "codegen rimless_wheel" in warning[0], warning
    codegen = _run(["make", "--no-print-directory", "codegen"], dest, env, log)
    assert codegen.stdout.count("-m codegen.generate") == 1 and "generated rimless_wheel" in codegen.stdout, codegen.stdout
    _run(["make", "--no-print-directory", "lib"], dest, env, log)
    lib_warning = subprocess.run([str(dest / ".venv" / "bin" / "python"), "-m", "pipeline.freshness", "warn"],
                                 cwd=dest, env=env, capture_output=True, text=True, check=True).stderr
    assert lib_warning == "", lib_warning
    # C users: the route under the walker's prefix, included by the library's umbrella header.
    prefix = "rimless_compass_hip_spring"
    header = (dest / "generated" / "rimless_wheel" / "c" / "rimless.h").read_text(encoding="utf-8")
    assert f"#include \"{prefix}_route.h\"" in header
    route = (dest / "generated" / NAME / "c" / f"{prefix}_route.h").read_text(encoding="utf-8")
    assert f"{prefix}_fixed_point(" in route

    probe = _run([str(dest / ".venv" / "bin" / "python"), "-c", _PROBE, json.dumps(STIFFNESSES)], tmp_path, env, log,
                 "the gaits")
    out = json.loads(probe.stdout)
    assert NAME in out["walkers"]
    spring_row = out["parameters"][-1]
    assert (spring_row["name"], spring_row["unit"], spring_row["default"]) == ("k", "N*m/rad", 0.0), spring_row
    # k >= 0 is the table's sign: a negative stiffness is refused by its reason code.
    assert out["negative_k"].startswith("PARAMETER_SIGN:") and "k must be non-negative" in out["negative_k"], \
        out["negative_k"]

    # (a) k = 0: the compass gait.
    plain, at_zero = out["compass_gait"], out["k"]["0.0"]
    measured = {"k = 0 state": float(np.max(np.abs(np.subtract(at_zero["state"], plain["state"])))),
                "k = 0 period": abs(at_zero["period"] - plain["period"])}
    assert measured["k = 0 state"] <= SAME_WALKER and measured["k = 0 period"] <= SAME_WALKER, (at_zero, plain)
    assert abs(plain["period"] - 0.7343463912) < 1e-9

    # (b) k > 0: the independent SciPy model, from the walker's state.
    for k in STIFFNESSES:
        found = out["k"][repr(k)]
        reference = scipy_model.fixed_point(scipy_model.CompassGait(k=k), found["state"])
        where = f"k = {k:g}"
        eigenvalues = [complex(re, im) for re, im in found["eigenvalues"]]
        measured |= {f"{where} state": float(np.max(np.abs(np.subtract(found["state"], reference.state)))),
                     f"{where} period": abs(found["period"] - reference.period),
                     f"{where} eigenvalues": _closest_distance(eigenvalues, reference.eigenvalues)}
        assert measured[f"{where} state"] <= REFERENCE, (where, found, reference)
        assert measured[f"{where} period"] <= REFERENCE, (where, found, reference)
        assert measured[f"{where} eigenvalues"] <= REFERENCE, (where, eigenvalues, reference)
        assert found["stable"] == bool(max(abs(e) for e in reference.eigenvalues) < 1), where
        # The spring changes the gait: far more than the tolerance from the compass gait's.
        assert abs(found["period"] - plain["period"]) > 1e3 * REFERENCE, (where, found["period"])

    # The docs' worked example (docs/walkers.md, "Adding a walker") runs in the copy and shows
    # the gait found here.
    (example,) = [block for block in _python_blocks((root / "docs" / "walkers.md").read_text(encoding="utf-8"))
                  if f'rimless.walker("{NAME}")' in block]
    _run([str(dest / ".venv" / "bin" / "python"), "-c", example], tmp_path, env, log, "the docs' example")
    shown = re.search(r"period (\d\.\d+)…, \|λ\| (\d\.\d+) \((\d\.\d+) s at k = 0\)", example)
    assert shown is not None, example
    stiff = out["k"][repr(10.0)]
    assert abs(stiff["period"] - float(shown[1])) < 10.0 ** -(len(shown[1]) - 2), (stiff["period"], shown[1])
    multiplier = max(abs(complex(re, im)) for re, im in stiff["eigenvalues"])
    assert abs(multiplier - float(shown[2])) <= 0.5 * 10.0 ** -(len(shown[2]) - 2), (multiplier, shown[2])
    assert abs(plain["period"] - float(shown[3])) < 10.0 ** -(len(shown[3]) - 2), (plain["period"], shown[3])

    # The command line takes the new parameter as an option named as in the table.
    cli = _run([str(dest / ".venv" / "bin" / "rimless"), "fixed-point", "--walker", NAME, "--k", "10", "--json"],
               tmp_path, env, log, "rimless fixed-point --k 10")
    assert json.loads(cli.stdout)["params"]["k"] == 10.0
    assert abs(json.loads(cli.stdout)["period"] - stiff["period"]) <= SAME_WALKER

    # Its docs page, written from the folder by the docs build's own module (figure and all).
    figure = tmp_path / f"{NAME}.png"
    write_page = ("import sys; from pathlib import Path; sys.path.insert(0, 'docs'); import walker_pages; "
                  f"print(walker_pages.page({NAME!r}, Path({str(figure)!r})))")
    page = _run([str(dest / ".venv" / "bin" / "python"), "-c", write_page], dest, env, log, "its docs page").stdout
    assert "``k``" in page and "N*m/rad" in page and "≥ 0" in page, page
    assert f"{plain['period']:.10f}" in page and "torsional hip spring" in page, page
    assert figure.is_file() and figure.stat().st_size > 1000

    # The walker-reference suite, unedited, picks the new folder up by its reference.py.
    _run([str(dest / ".venv" / "bin" / "python"), "-m", "pytest", "-p", "no:cacheprovider", "-q", "-n", "0",
          "-m", "not broad", "tests/test_walker_references.py", "-k", NAME], dest, env, log,
         "tests/test_walker_references.py -k compass_hip_spring")

    # Nothing outside the folder and generated/ changed (build outputs and the venv are ignored).
    changed = [line[3:] for line in _git(dest, "status", "--porcelain", "--untracked-files=all").splitlines()]
    outside = [path for path in changed if not path.startswith((f"walkers/{NAME}/", f"generated/{NAME}/"))]
    # Of the generated files of other walkers, only the wheel's umbrella header (one #include more)
    # and its manifest (which records the digests of what its codegen read).
    assert sorted(outside) == ["generated/rimless_wheel/c/manifest.json", "generated/rimless_wheel/c/rimless.h"], outside
    assert any(path.startswith(f"generated/{NAME}/c/") for path in changed), changed
    print(f"\nthe hip-spring walker from a folder: {time.monotonic() - start:.0f} s ({'; '.join(log)}); "
          + ", ".join(f"{name} {value:.1e}" for name, value in measured.items()))


# ---- the derivation base the folder stands on (derivations/lagrangian.py) ----------------------------
def test_the_base_derives_a_pendulum_from_its_energies():
    """Euler-Lagrange of one point mass m on a massless rod l, q from the downward vertical:
    m l^2 qdd = -m g l sin q, so qdd = -(g/l) sin q, and E = T + V is m l^2 qd^2/2 - m g l cos q."""
    import sympy as sp

    from derivations import lagrangian as base
    m, l, g = sp.symbols("m l g", positive=True)
    q, qd = sp.symbols("q qd", real=True)
    masses = ((m, l * sp.Matrix([sp.sin(q), -sp.cos(q)])),)
    T, V = base.kinetic_energy(masses, (q,), (qd,)), base.gravity_potential(masses, sp.Matrix([0, -g]))
    mass_matrix, rhs = base.euler_lagrange(base.lagrangian(T, V), (q,), (qd,))
    assert sp.simplify(mass_matrix[0, 0] - m * l**2) == 0
    assert sp.simplify(rhs[0] + m * g * l * sp.sin(q)) == 0
    assert sp.simplify(base.accelerations(mass_matrix, rhs)[0] + g / l * sp.sin(q)) == 0
    assert sp.simplify(base.energy(T, V) - (m * l**2 * qd**2 / 2 - m * g * l * sp.cos(q))) == 0


def test_the_base_heelstrike_is_the_hand_typed_compass_impact():
    """The base's impact, on Goswami's point masses (numbers for the parameters, so SymPy is quick),
    against verify/'s impact matrices typed by hand: the same post-impact velocities to 1e-13."""
    import sympy as sp

    from derivations import lagrangian as base
    reference = scipy_model.CompassGait(m=5.0, m_h=10.0, a=0.3, b=0.7)
    m, m_h, a, b = sp.Integer(5), sp.Integer(10), sp.Rational(3, 10), sp.Rational(7, 10)
    st, sw, std, swd = sp.symbols("st sw std swd", real=True)
    up = lambda angle: sp.Matrix([sp.sin(angle), sp.cos(angle)])

    def points(q):
        return ((m, a * up(q[0])), (m_h, (a + b) * up(q[0])), (m, (a + b) * up(q[0]) - b * up(q[1])))

    post = base.heelstrike(points, (st, sw), (std, swd), (sw, st), (a + b) * (up(st) - up(sw)))
    x = np.array([0.25, -0.15, -1.1, -0.4])   # on the guard at phi = 0.05: 0.25 - 0.15 = 2 phi
    at = dict(zip((st, sw, std, swd), x))
    assert np.allclose([float(v.subs(at)) for v in post], reference.reset(x)[2:], rtol=0, atol=1e-13)


def test_the_base_heelstrike_refuses_a_walker_that_is_not_two_legged():
    import sympy as sp

    from derivations import lagrangian as base
    q = sp.symbols("q0:3", real=True)
    with pytest.raises(ValueError, match="two coordinates and two velocities"):
        base.heelstrike(lambda _: (), q, q, q, sp.zeros(2, 1))
