"""rimless installed as its users install it: the wheel in a fresh venv, and the C library under a prefix.

Both build from this checkout with the project's own commands (pip's build backend, `make
install`), install outside it, and compare what the installed copy answers with the checkout.
"""
from __future__ import annotations

import ast
import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import rimless
from rimless import analytic, hybrid

VENV_BIN = Path(sys.executable).parent
# Every walker's public headers: its generated headers but CasADi's (*_casadi.h, which declare
# hidden functions): the rimless wheel's two and the two-legged walkers' routes.
PUBLIC_HEADERS = sorted(h.name for h in (Path(__file__).resolve().parent.parent / "generated").glob("*/c/*.h")
                        if not h.name.endswith("_casadi.h"))
# One worker builds the C prefix for every test of this module (pytest-xdist's loadgroup).
# The second tier (make check-generated): the installs build the library anew (make install, make wheel).
pytestmark = [pytest.mark.xdist_group("install"), pytest.mark.pipeline]
# The five-line CMake project of a C user (issue: "builds examples/c/qbar.c ... through CMake").
MAJOR_MINOR = ".".join(rimless.__version__.split(".")[:2])
CMAKE_PROJECT = f"""cmake_minimum_required(VERSION 3.15)
project(qbar_user C)
find_package(rimless {MAJOR_MINOR} REQUIRED)
add_executable(qbar qbar.c)
target_link_libraries(qbar PRIVATE rimless::rimless)
"""


def _run(cmd, **kw) -> subprocess.CompletedProcess:
    proc = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, check=False, **kw)
    assert proc.returncode == 0, f"{' '.join(map(str, cmd))}\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}"
    return proc


def _qbar_example_output(exe: Path, env: dict | None = None) -> dict[str, float]:
    p = rimless.Params()
    proc = _run([exe, *map(repr, (p.M, p.l, p.g, p.alpha, p.phi, 1.0, 0.1))], env=env)
    return {k: float(v) for k, v in (line.split() for line in proc.stdout.splitlines())}


def _cmake_version(cmake: str) -> tuple[int, ...]:
    first = _run([cmake, "--version"]).stdout.split()[2]
    return tuple(int(x) for x in first.split(".")[:2])


# The CMake a C user has: the system's (.ci/debian-packages.txt installs Debian's).
SYSTEM_CMAKE = shutil.which("cmake")


@pytest.fixture(scope="module")
def c_prefix(root, tmp_path_factory) -> Path:
    if SYSTEM_CMAKE is None or _cmake_version(SYSTEM_CMAKE) < (3, 21):
        pytest.fail("no CMake >= 3.21 on PATH: .ci/run installs Debian's (.ci/debian-packages.txt)")
    prefix = tmp_path_factory.mktemp("prefix")
    # A build tree of this test's own: pytest-xdist workers may each run this fixture at once.
    # `make install` with the system's CMake: no virtual environment is made or read.
    _run(["make", "-s", "install", f"PREFIX={prefix}", f"CMAKE_BUILD={tmp_path_factory.mktemp('cmake')}",
          "VENV=/nonexistent-venv"], cwd=root)
    return prefix


def test_make_install_picks_the_system_cmake_else_the_cmake_wheel_alone(root, tmp_path):
    """With a CMake >= 3.21 on PATH `make install` runs it; without one it installs the cmake wheel
    (the lock's version) alone into a small environment, never the development lock."""
    planned = _run(["make", "-n", "install", f"PREFIX={tmp_path / 'p'}"], cwd=root).stdout
    assert f'"{SYSTEM_CMAKE}" -S .' in planned, planned
    env_dir = tmp_path / "cmake-env"
    without = ["SYSTEM_CMAKE=", f"CMAKE_ENV={env_dir}"]
    planned = _run(["make", "-n", "install", f"PREFIX={tmp_path / 'p'}", *without], cwd=root).stdout
    assert f'"{env_dir}/bin/cmake" -S .' in planned, planned
    _run(["make", "-s", f"{env_dir}/bin/cmake", *without], cwd=root)
    installed = _run([env_dir / "bin" / "python", "-m", "pip", "list", "--format=freeze",
                      "--disable-pip-version-check", "--exclude", "pip", "--exclude", "setuptools"]).stdout.split()
    locked = next(line for line in (root / "requirements.lock").read_text().splitlines() if line.startswith("cmake=="))
    assert installed == [locked], installed


def test_make_install_lays_out_a_c_library(c_prefix):
    lib = c_prefix / "lib"
    version = rimless.__version__
    major_minor = ".".join(version.split(".")[:2])
    assert (lib / "librimless.so").resolve().name == f"librimless.so.{version}"
    assert (lib / f"librimless.so.{major_minor}").is_symlink()
    soname = _run(["readelf", "-d", lib / "librimless.so"]).stdout
    assert f"Library soname: [librimless.so.{major_minor}]" in soname
    assert (lib / "librimless.a").is_file()
    # The public headers only: CasADi's generated headers declare hidden functions and stay private.
    assert {"rimless.h", "rimless_hybrid.h", "rimless_compass_route.h"} <= set(PUBLIC_HEADERS)
    assert sorted(p.name for p in (c_prefix / "include" / "rimless").iterdir()) == PUBLIC_HEADERS
    assert (lib / "cmake" / "rimless" / "rimlessConfig.cmake").is_file()
    pc = (lib / "pkgconfig" / "rimless.pc").read_text()
    assert f"Version: {version}" in pc and "-lrimless" in pc


def test_c_example_builds_through_pkg_config(root, c_prefix, tmp_path):
    env = {**os.environ, "PKG_CONFIG_PATH": str(c_prefix / "lib" / "pkgconfig")}
    flags = _run(["pkg-config", "--cflags", "--libs", "rimless"], env=env).stdout.split()
    exe = tmp_path / "qbar"
    _run(["gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-o", exe,
          root / "examples" / "c" / "qbar.c", *flags, "-lm"])
    out = _qbar_example_output(exe, env={**os.environ, "LD_LIBRARY_PATH": str(c_prefix / "lib")})
    assert out["qbar"] == analytic.qbar(1.0, 0.1)
    assert out["steady_velocity"] == analytic.steady_velocity(1.0, 0.1)
    assert out["qbar_nonlinear"] == hybrid.qbar(1.0, 0.1, model="nonlinear")


def test_c_example_builds_through_cmake_find_package(root, c_prefix, tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    (src / "CMakeLists.txt").write_text(CMAKE_PROJECT)
    shutil.copy(root / "examples" / "c" / "qbar.c", src / "qbar.c")
    cmake = SYSTEM_CMAKE or VENV_BIN / "cmake"
    _run([cmake, "-S", src, "-B", tmp_path / "build", f"-DCMAKE_PREFIX_PATH={c_prefix}"])
    _run([cmake, "--build", tmp_path / "build"])
    out = _qbar_example_output(tmp_path / "build" / "qbar")   # CMake's build RPATH finds the library
    assert out["qbar"] == analytic.qbar(1.0, 0.1)
    assert out["linear_period"] == analytic.linear_period(1.0, 0.1)
    assert out["period_nonlinear"] == hybrid.fixed_point(1.0, 0.1, model="nonlinear").period


SMOKE = """
import json, rimless
from rimless import analytic, hybrid
print(json.dumps({
    "file": rimless.__file__, "version": rimless.__version__,
    "qbar": analytic.qbar(1.0, 0.1), "qbar_array": list(analytic.qbar([0.5, 1.0], 0.1)),
    "check": analytic.check(-2.0, 0.15),
    "exact_qbar_nonlinear": hybrid.qbar(1.0, 0.1, model="nonlinear"),
}))
"""


def _readme_python_block() -> str:
    """The README's first Python example (its quick start), as a user would paste it."""
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    return readme.split("```python\n", 1)[1].split("```", 1)[0]


# Runs the Python source on stdin statement by statement and prints the value of each expression
# statement, one line each, to every digit (arrays as lists): the values a user pasting it sees.
SHOW_VALUES = """
import ast, sys
import numpy as np
source = sys.stdin.read()
namespace = {}
for node in ast.parse(source).body:
    if isinstance(node, ast.Expr):
        value = eval(compile(ast.Expression(node.value), "<readme>", "eval"), namespace)
        print(repr(value if isinstance(value, str) else np.asarray(value).tolist()))
    else:
        exec(compile(ast.Module([node], []), "<readme>", "exec"), namespace)
"""


def test_repaired_wheel_installs_into_a_fresh_venv_and_runs_the_readme_from_elsewhere(root, tmp_path):
    """`make wheel` (scikit-build-core in the checkout's build tree, then auditwheel repair): a
    py3-none manylinux wheel. Installed with only its dependencies (casadi, numpy; SciPy for the
    [basin] extra, at the lock's versions) into a new venv, it answers a smoke analysis, the CLI
    and the README's quick start from a directory outside the checkout, with no compiler on PATH."""
    dist = tmp_path / "dist"
    _run(["make", "-s", "wheel", f"WHEEL_DIR={dist}"], cwd=root)
    wheels = list(dist.glob("rimless-*.whl"))
    assert len(wheels) == 1 and "-py3-none-manylinux_" in wheels[0].name, wheels
    wheel = wheels[0]
    wheel = next(dist.glob("rimless-*.whl"))
    names = set(zipfile.ZipFile(wheel).namelist())
    for member in ("rimless/_data/librimless.so", "rimless/_data/rimless_wheel/manifest.json", "rimless/_data/paper.toml",
                   "rimless/_data/include/rimless.h", "rimless/_data/include/rimless_hybrid.h",
                   "rimless/_data/rimless_wheel/casadi/stance_acceleration_nonlinear.casadi",
                   "rimless/_data/rimless_wheel/casadi/MANIFEST.json",
                   "rimless/py.typed", "rimless/cli.py"):
        assert member in names, member
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)
    assert sorted(n for n in names if n.startswith("rimless/_data/include/") and not n.endswith("/")) == [
        f"rimless/_data/include/{h}" for h in PUBLIC_HEADERS]
    assert not any(n.startswith(("derivations/", "codegen/", "walkers/", "tests/", "generated/")) for n in names)

    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", venv])
    pip = venv / "bin" / "pip"
    _run([pip, "install", "--quiet", "--disable-pip-version-check", "-c", root / "requirements.lock",
          f"rimless[basin] @ {wheel.as_uri()}"])
    requires = [line for line in _run([pip, "show", "rimless"]).stdout.splitlines() if line.startswith("Requires:")]
    assert requires == ["Requires: casadi, numpy"], requires

    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {"PATH": str(venv / "bin"), "HOME": str(tmp_path), "LANG": "C.UTF-8"}   # no gcc, no cc on PATH
    got = json.loads(_run([venv / "bin" / "python", "-c", SMOKE], cwd=elsewhere, env=env).stdout)
    assert Path(got["file"]).is_relative_to(venv), got["file"]
    assert got["version"] == rimless.__version__
    assert got["qbar"] == analytic.qbar(1.0, 0.1)
    assert got["qbar_array"] == list(analytic.qbar([0.5, 1.0], 0.1))
    assert got["check"] == analytic.check(-2.0, 0.15)
    assert got["exact_qbar_nonlinear"] == hybrid.qbar(1.0, 0.1, model="nonlinear")

    cli = _run([venv / "bin" / "rimless", "qbar", "1", "0.1", "--json"], cwd=elsewhere, env=env)
    assert json.loads(cli.stdout)["qbar"] == analytic.qbar(1.0, 0.1)
    refused = subprocess.run([venv / "bin" / "rimless", "check", "-2", "0.15"], cwd=elsewhere, env=env,
                             capture_output=True, text=True, check=False)
    assert refused.returncode == 2 and refused.stderr.startswith("rimless: BARRIER_AFTER_TORQUE:")
    # The quick start's values from the wheel, each the checkout's to the last digit.
    block = _readme_python_block()
    quick_start = _run([venv / "bin" / "python", "-c", SHOW_VALUES], input=block, cwd=elsewhere, env=env)
    assert quick_start.stderr == "", quick_start.stderr
    checkout = _run([sys.executable, "-c", SHOW_VALUES], input=block, cwd=root)
    expressions = sum(isinstance(node, ast.Expr) for node in ast.parse(block).body)
    assert expressions >= 5 and len(quick_start.stdout.splitlines()) == expressions, quick_start.stdout
    assert quick_start.stdout.splitlines() == checkout.stdout.splitlines()


def test_cibuildwheel_plans_cpython_311_to_313_on_linux_and_macos(root):
    """pyproject's [tool.cibuildwheel]: CPython 3.11-3.13, Linux x86_64 and aarch64 (manylinux, no
    musllinux), and macOS, as cibuildwheel itself reads it (no container is started)."""
    cibuildwheel = VENV_BIN / "cibuildwheel"
    linux = _run([cibuildwheel, "--print-build-identifiers", "--platform", "linux", "--archs", "x86_64,aarch64", root],
                 cwd=root).stdout.split()
    assert sorted(linux) == sorted(f"cp3{v}-manylinux_{a}" for v in (11, 12, 13) for a in ("x86_64", "aarch64"))
    macos = _run([cibuildwheel, "--print-build-identifiers", "--platform", "macos", "--archs", "x86_64,arm64", root],
                 cwd=root).stdout.split()
    assert sorted(macos) == sorted(f"cp3{v}-macosx_{a}" for v in (11, 12, 13) for a in ("x86_64", "arm64"))
