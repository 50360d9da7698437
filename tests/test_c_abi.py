"""The C library's ABI: it exports exactly what the public headers declare, every symbol the
Python package and casadi.external load among them; the version it reports is the package's;
concurrent first batches do not race; a batch too large for memory is refused, not run."""
from __future__ import annotations

import ctypes
import re
import subprocess
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

import rimless
from rimless import _library

ROOT = Path(__file__).resolve().parent.parent
C_DIR = ROOT / "generated" / "rimless_wheel" / "c"
# Every walker's public headers (CMakeLists.txt installs generated/*/c/*.h but CasADi's *_casadi.h).
PUBLIC_HEADERS = tuple(sorted(h for h in ROOT.glob("generated/*/c/*.h") if not h.name.endswith("_casadi.h")))


def _strip_comments(text: str) -> str:
    return re.sub(r"/\*.*?\*/", " ", text, flags=re.DOTALL)


def declared_functions() -> set[str]:
    """Every function the public headers declare. Each top-level prototype (a line that starts a
    declaration of a rimless_ function) must carry RIMLESS_API: one without it would be hidden."""
    names: set[str] = set()
    for header in PUBLIC_HEADERS:
        text = _strip_comments(header.read_text())
        prototypes = re.findall(r"^(RIMLESS_API )?(?!typedef|#)[A-Za-z_][\w \*]*?\b(rimless_\w+)\(", text, re.MULTILINE)
        unmarked = [name for api, name in prototypes if not api]
        assert unmarked == [], f"{header} declares functions without RIMLESS_API: {unmarked}"
        names |= {name for _, name in prototypes}
    return names


def exported_functions(library: Path) -> set[str]:
    """The dynamic symbols `library` defines (nm -D --defined-only)."""
    out = subprocess.run(["nm", "-D", "--defined-only", str(library)], capture_output=True, text=True,
                         check=True).stdout
    return {line.split()[-1] for line in out.splitlines() if line.strip()}


@pytest.fixture(scope="module")
def session_library(c_build, tmp_path_factory) -> Path:
    """The session's strict build of generated/rimless_wheel/c linked into a shared library by plain gcc, with no
    visibility flag: the sources alone decide what is exported, whatever builds them."""
    library = tmp_path_factory.mktemp("abi") / "librimless_session.so"
    subprocess.run(["gcc", "-shared", "-o", str(library), *map(str, c_build("strict").objects.values()),
                    "-pthread", "-lm"], check=True)
    return library


@pytest.mark.parametrize("which", ["installed", "session"])
def test_exported_symbols_are_exactly_the_declared_api(which, request):
    """nm -D of the library against the headers' declarations, both ways: nothing declared is
    missing, and nothing else (CasADi's internals, helpers) is exported."""
    library = _library.library_path() if which == "installed" else request.getfixturevalue("session_library")
    declared, exported = declared_functions(), exported_functions(library)
    assert sorted(declared - exported) == [], "declared but not exported"
    assert sorted(exported - declared) == [], "exported but not declared"
    # The parse sees the whole API: every analytic function of the manifest, scalar and batch.
    manifest = _library.manifest()
    api = {f"rimless_{f['name']}" for f in manifest["functions"]}
    api |= {f"rimless_{f['name']}_batch" for f in manifest["functions"] if f["inputs"]}
    assert api <= declared and len(declared) == len(exported) > len(api)


def test_every_symbol_python_loads_is_exported():
    """What rimless/ opens by ctypes (lib.rimless_..., and rimless_<name>[_batch] for every function
    of the manifest, bound in _binding.py) and what casadi.external loads (the fast route's
    Functions in CasADi's convention, with their companions) is in the exported set."""
    exported = exported_functions(_library.library_path())
    source = "\n".join(p.read_text() for p in (ROOT / "rimless").rglob("*.py") if "_data" not in p.parts)
    by_attribute = set(re.findall(r"\blib\.(rimless_\w+)", source))
    # Names built from the walker's C prefix (rimless._binding.C_PREFIX) and the fast route's entry points.
    from rimless.hybrid._fixed_point import HYBRID_ENTRY_POINTS
    prefix = _library.manifest()["walker"]["c_prefix"]
    by_attribute |= {f"{prefix}_hybrid_{name}" for name in HYBRID_ENTRY_POINTS}
    assert {"rimless_hybrid_gait", "rimless_hybrid_gait_batch", "rimless_hybrid_accept_gait",
            "rimless_set_num_threads"} <= by_attribute
    manifest = _library.manifest()
    bound = {f"rimless_{f['name']}" for f in manifest["functions"]}
    bound |= {f"rimless_{f['name']}_batch" for f in manifest["functions"] if f["inputs"]}
    routes = [name for names in manifest["hybrid"]["functions"].values() for name in names]
    companions = ("checkout", "release", "incref", "decref", "n_in", "n_out", "default_in", "name_in", "name_out",
                  "sparsity_in", "sparsity_out", "work")
    external = {f"{name}_{c}" for name in routes for c in companions} | set(routes)
    missing = (by_attribute | bound | external) - exported
    assert sorted(missing) == []


@pytest.mark.parametrize("model", ["linear", "nonlinear"])
def test_casadi_external_loads_the_fast_route_from_the_library(model):
    """casadi.external on the shipped library: the fast route in CasADi's convention, with named
    inputs (v_guess, u0, t_set, p) and a gait vector out, agreeing with the serialised Function
    (which holds the guess inside) when started from that Function's own thd_plus."""
    name = _library.manifest()["hybrid"]["functions"][model][0]
    f = ca.external(name, str(_library.library_path()))
    assert f.name_in() == ["v_guess", "u0", "t_set", "p"] and f.n_out() == 1
    p = rimless.Params()
    p_vector = [getattr(p, n) for n in _library.manifest()["parameters"]]
    assert f.size1_in(3) == len(p_vector)
    shipped = ca.Function.load(str(_library.casadi_dir() / f"hybrid_gait_{model}.casadi"))
    reference = np.array(shipped(1.0, 0.1, p_vector)).ravel()
    gait = np.array(f(reference[0], 1.0, 0.1, p_vector)).ravel()
    assert gait.shape == (len(_library.manifest()["hybrid"]["gait_fields"]),)
    # The same Newton converged from the converged point: the fixed point and multiplier to rounding.
    assert np.allclose(gait[:3], reference[:3], rtol=1e-12, atol=0)


def test_version_macros_and_function_are_the_package_version(root, tmp_path, c_build):
    """RIMLESS_VERSION_MAJOR/MINOR/PATCH and _STRING in the headers and rimless_version() of the
    library, from C, against rimless.__version__ (rimless/_version.py, the one place)."""
    exe = c_build("strict").link(root / "tests" / "c" / "version_driver.c", tmp_path / "version_driver")
    proc = subprocess.run([str(exe)], capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.split() == ["macros", rimless.__version__, "string", rimless.__version__,
                                   "library", rimless.__version__]
    lib = ctypes.CDLL(str(_library.library_path()))
    lib.rimless_version.restype = ctypes.c_char_p
    lib.rimless_version.argtypes = []
    assert lib.rimless_version().decode() == rimless.__version__


def test_concurrent_first_batches_do_not_race(root, tmp_path, c_build):
    """A fresh process whose four threads all make their first library call at once, a batch
    (analytic and hybrid): under ThreadSanitizer no data race (the default thread count is chosen
    under pthread_once), and every thread sees the same count. Three fresh processes."""
    exe = c_build("tsan").link(root / "tests" / "c" / "first_call_driver.c", tmp_path / "first_call_driver")
    for _ in range(3):
        proc = subprocess.run([str(exe)], capture_output=True, text=True, check=False)
        assert proc.returncode == 0, proc.stderr
        assert "ThreadSanitizer" not in proc.stderr, proc.stderr
        assert "first calls failed points 0 threads agree 1" in proc.stdout, proc.stdout


# ---- batch sizes: n * size beyond PTRDIFF_MAX ---------------------------------------------------
SIZE_MAX = 2**64 - 1
PTRDIFF_MAX = 2**63 - 1


def _too_large_driver(manifest: dict) -> tuple[str, list[tuple[str, int, int]]]:
    """A C driver calling every batch entry with out == u0 (every input the same small buffer) and
    sizes n whose byte count does not fit: n = 2^61 (the reported case, where 8 n wraps to 0), the
    smallest n whose byte count wraps past SIZE_MAX, and the smallest beyond PTRDIFF_MAX; and at
    the largest n that fits, where the overlap must still be seen. Each call prints its return."""
    cases: list[tuple[str, int, int]] = []     # (function, n, expected return's kind: 1 too large, 0 overlap)
    calls = []

    def sizes(value_bytes: int) -> list[tuple[int, int]]:
        return [(2**61, 1), (SIZE_MAX // value_bytes + 1, 1), (PTRDIFF_MAX // value_bytes + 1, 1),
                (PTRDIFF_MAX // value_bytes, 0)]

    for f in manifest["functions"]:
        if not f["inputs"]:
            continue
        inputs = ", ".join("buffer" for _ in f["inputs"])
        for n, kind in sizes(8 * f["n_value"]):
            for status in ("NULL", "status"):
                cases.append((f["name"], n, kind))
                calls.append(f'  report("{f["name"]}", {n}u, rimless_{f["name"]}_batch(&p, {inputs}, (size_t){n}u, '
                             f'buffer, {status}));')
    gait_n = len(manifest["hybrid"]["gait_fields"])
    for n, kind in [(2**60, 1)] + sizes(8 * gait_n):
        for status in ("NULL", "status"):
            cases.append(("hybrid_gait", n, kind))
            calls.append(f'  report("hybrid_gait", {n}u, rimless_hybrid_gait_batch(&p, RIMLESS_MODEL_NONLINEAR, '
                         f'buffer, buffer, (size_t){n}u, buffer, {status}));')
    source = f"""/* Generated by tests/test_c_abi.py: every batch entry at sizes that do not fit. */
#include <math.h>
#include <stdio.h>

#include "rimless.h"
#include "rimless_hybrid.h"

static double buffer[64];
static int status[64];
static int untouched = 1;

static void report(const char *name, unsigned long long n, int result) {{
  int i;
  for (i = 0; i < 64; ++i) untouched = untouched && buffer[i] == 0.25 && status[i] == 7;
  printf("%s %llu %d\\n", name, n, result);
}}

int main(void) {{
  const rimless_params p = {{1.0, 1.0, 9.81, 0.7853981633974483, 0.1, 0.0}};
  int i;
  for (i = 0; i < 64; ++i) {{
    buffer[i] = 0.25;
    status[i] = 7;
  }}
{chr(10).join(calls)}
  printf("untouched %d\\n", untouched);
  return 0;
}}
"""
    return source, cases


def test_batch_too_large_is_refused_in_every_batch_entry(tmp_path, c_build):
    """Under ASan/UBSan: every batch entry (each analytic _batch of the manifest and
    rimless_hybrid_gait_batch), given n whose output would exceed PTRDIFF_MAX bytes, returns
    -RIMLESS_ERR_BATCH_TOO_LARGE and writes nothing, where n * size wrapped to a small number
    and the call crashed before; at the largest n that fits, out == u0 is still seen as an
    overlap (the check compares by differences, which do not wrap)."""
    manifest = _library.manifest()
    codes = {s["name"]: s["code"] for s in manifest["statuses"]}
    source, cases = _too_large_driver(manifest)
    driver = tmp_path / "too_large_driver.c"
    driver.write_text(source)
    exe = c_build("asan-ubsan").link(driver, tmp_path / "too_large_driver")
    proc = subprocess.run([str(exe)], capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "runtime error" not in proc.stderr and "Sanitizer" not in proc.stderr, proc.stderr[-3000:]
    lines = proc.stdout.splitlines()
    assert lines[-1] == "untouched 1"
    results = [line.split() for line in lines[:-1]]
    assert len(results) == len(cases)
    expected = {1: -codes["BATCH_TOO_LARGE"], 0: -codes["OVERLAPPING_BUFFERS"]}
    for (name, n, kind), (got_name, got_n, got) in zip(cases, results):
        assert (got_name, int(got_n), int(got)) == (name, n, expected[kind])
    assert {name for name, _, _ in cases} >= {"qbar", "step_map", "paper_qbar_second_order", "hybrid_gait"}


def test_batch_too_large_is_a_named_reason():
    """The new wrapper status reaches Python through the manifest like every other."""
    names = {s["name"]: s for s in _library.manifest()["statuses"]}
    assert "BATCH_TOO_LARGE" in names and "PTRDIFF_MAX" in names["BATCH_TOO_LARGE"]["message"]
    assert rimless.errors.reasons()["BATCH_TOO_LARGE"][0] == names["BATCH_TOO_LARGE"]["code"]
