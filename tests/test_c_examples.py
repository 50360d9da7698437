"""The whole C API behind one include, and the C examples (examples/c/) that use it.

rimless.h, as the installed package ships it (rimless.include_dir()), includes every walker's
route header, so `#include "rimless.h"` alone gives the whole C API; each header compiles on its
own and before or after the others under the strict flags. Each example includes rimless.h and
nothing else of the library, compiles strictly, and prints what the Python API gives for the
same call: the same C function behind both, so the numbers are the same bits.
"""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import rimless
from rimless import _library, _two_legged_route

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples" / "c"
# The house's strict flags for the generated C (STYLE.md, "From CasADi's own tests").
STRICT = ("-std=c99", "-O2", "-pedantic", "-Wall", "-Wextra", "-Werror")
INCLUDE = Path(rimless.include_dir())
LOCAL_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.MULTILINE)



def _public_headers() -> list[str]:
    """The headers the package installs for C users (CasADi's own stay private to the sources)."""
    return sorted(p.name for p in INCLUDE.glob("*.h"))


def _route_headers_of_manifests() -> list[str]:
    """Every route header the walkers' manifests record: each walker's generated route and its
    variants' routes."""
    out = []
    for name in rimless.walkers():
        route = _library.manifest(name).get("generated_route") or {}
        if route:
            out += [route["header"], *(v["header"] for v in route.get("variants", {}).values())]
    return out


def test_rimless_h_includes_every_route_header():
    includes = LOCAL_INCLUDE.findall((INCLUDE / "rimless.h").read_text(encoding="utf-8"))
    routes = sorted(p.name for p in INCLUDE.glob("*route*.h"))
    assert routes, f"no *route*.h in {INCLUDE}"
    assert set(routes) <= set(includes), sorted(set(routes) - set(includes))
    # ... the walkers' own record of them, and every header the package installs, nothing more.
    assert sorted(_route_headers_of_manifests()) == routes
    assert sorted({"rimless.h", *includes}) == _public_headers()


@pytest.mark.parametrize("first", _public_headers())
def test_each_header_is_self_contained_and_guarded(tmp_path, first):
    """A header alone, then rimless.h after it (and a second time): compiles under the strict flags
    in C99 and C++ alike, with no duplicate definition whatever the order."""
    source = tmp_path / "tu.c"
    source.write_text(f'#include "{first}"\n#include "rimless.h"\n#include "{first}"\n'
                      "int main(void) { return RIMLESS_VERSION_MAJOR < 0; }\n")
    for compiler in (["gcc", *STRICT], ["g++", "-x", "c++", "-std=c++11", "-pedantic", "-Wall", "-Wextra", "-Werror"]):
        assert shutil.which(compiler[0]) is not None, f"the headers' check needs {compiler[0]} on PATH"
        proc = subprocess.run([*compiler, "-fsyntax-only", f"-I{INCLUDE}", str(source)], capture_output=True, text=True, check=False)
        assert proc.returncode == 0, proc.stderr


def _build(tmp_path: Path, name: str) -> Path:
    """examples/c/<name>.c, compiled strictly against the installed headers and library."""
    assert shutil.which("gcc") is not None, "the C examples need gcc on PATH"
    library = Path(rimless.library_path()).parent
    exe = tmp_path / name
    subprocess.run(["gcc", *STRICT, f"-I{INCLUDE}", str(EXAMPLES / f"{name}.c"), f"-L{library}", "-lrimless",
                    f"-Wl,-rpath,{library}", "-lm", "-o", str(exe)], check=True, capture_output=True, text=True)
    return exe


def _run(exe: Path, args) -> dict[str, float]:
    proc = subprocess.run([str(exe), *map(repr, args)], capture_output=True, text=True, check=True)
    return {key: float(value) for key, value in (line.split() for line in proc.stdout.splitlines())}


def test_every_example_includes_only_rimless_h():
    examples = sorted(EXAMPLES.glob("*.c"))
    assert {p.stem for p in examples} >= {"qbar", "simplest_gait", "compass_gait"}
    for path in examples:
        assert LOCAL_INCLUDE.findall(path.read_text(encoding="utf-8")) == ["rimless.h"], path


def test_qbar_example_prints_the_wheels_qbar_and_multipliers(tmp_path, paper_params):
    w = rimless.walker("rimless_wheel")
    p = w.Params()
    c = paper_params["control"]
    u0, t_set = float(c["u0"]), float(c["t_set"])
    out = _run(_build(tmp_path, "qbar"), [p.M, p.l, p.g, p.alpha, p.phi, u0, t_set])
    assert out["qbar"] == rimless.analytic.qbar(u0, t_set, p)
    assert out["multiplier"] == rimless.analytic.multiplier(u0, t_set, p)
    gait = w.hybrid.fixed_point(u0, t_set, p)
    assert out["qbar_nonlinear"] == gait.qbar
    assert out["period_nonlinear"] == gait.period
    # λ = R̄ Q̄: the example forms it as cos(alpha) Q̄ (the header's statement), rimless from the
    # derived impact ratio; the two products may differ in the last bit.
    assert out["lambda_nonlinear"] == pytest.approx(gait.multiplier, rel=4e-16, abs=0)


def _seeded(name: str) -> tuple[object, object, list[dict]]:
    w = rimless.walker(name)
    return w, w.Params(), _library.manifest(name)["walker"]["gaits"]


def _params(name: str, params) -> list[float]:
    return [float(getattr(params, n)) for n in _library.manifest(name)["parameters"]]


def test_simplest_gait_example_prints_the_python_gait(tmp_path):
    w, p, seeds = _seeded("simplest_walker")
    exe = _build(tmp_path, "simplest_gait")
    n = len(w.state)
    for seed in seeds:
        gait = w.hybrid.fixed_point(seed["state"], p)
        out = _run(exe, [*_params("simplest_walker", p), *seed["state"]])
        assert tuple(out[s] for s in w.state) == gait.state, seed["name"]
        assert out["period"] == gait.period
        jacobian = np.array([[out[f"jacobian_{i}_{j}"] for j in range(n)] for i in range(n)])
        # The printed Jacobian's eigenvalues are the gait's multipliers λ (numpy on the same matrix).
        assert np.sort_complex(np.linalg.eigvals(jacobian)) == pytest.approx(np.sort_complex(gait.eigenvalues),
                                                                               abs=1e-15)


def test_compass_gait_example_prints_both_routes(tmp_path):
    w, p, seeds = _seeded("compass_gait")
    exe = _build(tmp_path, "compass_gait")
    n = len(w.state)
    for seed in seeds:
        values = _params("compass_gait", p)
        out = _run(exe, [*values, *seed["state"]])
        for model in w.variants:
            # Bit for bit: the library's binding of the same C entry point at the same parameters.
            route = None if model == w.variants[0] else model
            state, period, jacobian = _two_legged_route.fixed_point("compass_gait", seed["state"], values, route)
            assert tuple(out[f"{model}_{s}"] for s in w.state) == state, model
            assert out[f"{model}_period"] == period, model
            printed = np.array([[out[f"{model}_jacobian_{i}_{j}"] for j in range(n)] for i in range(n)])
            assert np.array_equal(printed, jacobian), model
            # The protocol's gait runs the route in the walker's time unit (g = l, then mapped back:
            # #27), so it agrees to rounding, not in every bit.
            gait = w.hybrid.fixed_point(seed["state"], p, model=model)
            assert max(abs(a - b) for a, b in zip(state, gait.state)) <= 1e-12 and abs(period - gait.period) <= 1e-12
            assert np.sort_complex(np.linalg.eigvals(printed)) == pytest.approx(
                np.sort_complex(gait.eigenvalues), abs=1e-11), model


def test_examples_refuse_bad_input(tmp_path):
    """A word where a number belongs (exit 2), and a guess from which the walker falls (exit 1,
    the route's status on stderr)."""
    exe = _build(tmp_path, "simplest_gait")
    bad = subprocess.run([str(exe), "0.009", "abc", "0", "0", "0"], capture_output=True, text=True, check=False)
    assert bad.returncode == 2 and "not a number" in bad.stderr
    fall = subprocess.run([str(exe), "0.009", "1.5", "3", "3", "0"], capture_output=True, text=True, check=False)
    assert fall.returncode == 1 and "no gait near the guess: status" in fall.stderr
