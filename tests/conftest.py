"""Shared fixtures: seeded random points, the paper's parameters, clean copies of the checkout and
the generated C compiled once per flavour."""
from __future__ import annotations

import fcntl
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tomllib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
# Every walker's generated C (generated/<walker>/c/), as the one library holds them all.
C_SOURCES = sorted(ROOT.glob("generated/*/c/*.c"))
C_INCLUDES = [flag for d in sorted(ROOT.glob("generated/*/c")) for flag in ("-I", str(d))]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def paper_params() -> dict:
    return tomllib.loads((ROOT / "params" / "paper.toml").read_text())


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20131)


@pytest.fixture(scope="session")
def copy_checkout():
    """copy(root, dest): what a fresh clone would hold (tracked files, new files git does not ignore)."""
    return _copy_checkout


def _copy_checkout(root: Path, dest: Path) -> Path:
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=root, capture_output=True,
                           text=True, check=True).stdout.splitlines()
    for f in files:
        if (root / f).is_file():
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(root / f, dest / f)
    return dest


@pytest.fixture(scope="session")
def walker():
    """walker(alpha, slope, M=1, l=1, g=1, d=0): a valid walker in units of M, l and g
    (rimless.params.walker_at_slope_fraction, the one sampler)."""
    from rimless.params import walker_at_slope_fraction

    def unit_walker(alpha, slope, M=1.0, l=1.0, g=1.0, d=0.0):
        return walker_at_slope_fraction(alpha, slope, M=M, l=l, g=g, d=d)
    return unit_walker


# ---- The generated C, compiled once per test session and flavour -------------------------------
# The C library is ~80k generated lines: compiling it takes most of a C test's time. Each flavour
# is compiled once per session into a static archive that every driver of that flavour links
# against. Under pytest-xdist the workers share one build directory (behind a lock), keyed by the
# sources' and flags' digest, so that a stale archive can never be reused.
C_STRICT = ("-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror")
C_FLAVOURS = {
    # The strictest warnings at -O3 (CMake builds at -O2; -O3 analyses more and warns more).
    "strict": ("-O3", "-fPIC"),
    # The sanitizers at -O0: every access stays in the code they instrument, and gcc compiles
    # CasADi's long straight-line functions four times faster than at -O1 (6 s against 27 s for
    # rimless_hybrid_casadi.c under ASan).
    "asan-ubsan": ("-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-g", "-O0"),
    "tsan": ("-fsanitize=thread", "-g", "-O0"),
}


@dataclass(frozen=True)
class CBuild:
    """One flavour of the generated C: its flags, its object files by source stem, its archive."""
    flags: tuple[str, ...]
    objects: dict[str, Path]
    archive: Path

    def link(self, driver: Path, exe: Path) -> Path:
        """Compile `driver` with the same flags and link it against this flavour's archive."""
        subprocess.run(["gcc", *C_STRICT, *self.flags, "-pthread", *C_INCLUDES, "-o", str(exe),
                        str(driver), str(self.archive), "-lm"], check=True)
        return exe


def _shared_dir(tmp_path_factory, worker_id: str) -> Path:
    base = tmp_path_factory.getbasetemp()
    return base if worker_id == "master" else base.parent


def _compile_flavour(directory: Path, flags: tuple[str, ...]) -> CBuild:
    sources = C_SOURCES
    key = hashlib.sha256(repr(flags).encode() + b"".join(s.read_bytes() for s in sources)).hexdigest()[:16]
    out = directory / f"c-{key}"
    objects = {s.stem: out / f"{s.stem}.o" for s in sources}
    archive = out / "librimless_test.a"
    out.mkdir(parents=True, exist_ok=True)
    with open(out / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)   # the other worker waits here for the same flavour
        if not archive.exists():
            def compile_one(source: Path) -> None:
                subprocess.run(["gcc", *C_STRICT, *flags, "-pthread", *C_INCLUDES, "-c", "-o", str(objects[source.stem]),
                                str(source)], check=True)
            # The two large files in parallel: the machine's two cores.
            with ThreadPoolExecutor(max_workers=2) as pool:
                list(pool.map(compile_one, sorted(sources, key=lambda s: -s.stat().st_size)))
            subprocess.run(["ar", "rcs", str(archive) + ".tmp", *map(str, objects.values())], check=True)
            os.replace(str(archive) + ".tmp", archive)
    return CBuild(flags, objects, archive)


@pytest.fixture(scope="session")
def c_build(tmp_path_factory, worker_id):
    """c_build(flavour) -> CBuild: the generated C compiled with C_FLAVOURS[flavour], once."""
    directory = _shared_dir(tmp_path_factory, worker_id)
    cache: dict[str, CBuild] = {}

    def get(flavour: str) -> CBuild:
        if flavour not in cache:
            cache[flavour] = _compile_flavour(directory, C_FLAVOURS[flavour])
        return cache[flavour]
    return get


# ---- `make verify`, once per session -------------------------------------------------------------
@dataclass(frozen=True)
class Verification:
    """What `python -m verify` wrote and said, on the paper's parameters."""
    directory: Path          # holds verification.json and sweeps.json
    returncode: int
    stdout: str

    @property
    def result(self) -> dict:
        return json.loads((self.directory / "verification.json").read_text())


@pytest.fixture(scope="session")
def verification(tmp_path_factory, worker_id) -> Verification:
    """`python -m verify` run once per session (shared by the xdist workers): the checks of
    verify/ asserted by test_verify.py, and the verification result the clean-copy report reuses."""
    directory = _shared_dir(tmp_path_factory, worker_id) / "verification"
    directory.mkdir(parents=True, exist_ok=True)
    log = directory / "run.json"
    with open(directory / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not log.exists():
            proc = subprocess.run([sys.executable, "-m", "verify", str(directory), "--params",
                                   str(ROOT / "params" / "paper.toml")], cwd=ROOT, capture_output=True, text=True, check=False)
            log.write_text(json.dumps({"returncode": proc.returncode, "stdout": proc.stdout + proc.stderr[-4000:]}))
    run = json.loads(log.read_text())
    return Verification(directory, run["returncode"], run["stdout"])


# ---- `make test` and `make check-generated` leave generated/ as they found it ---------------------
# generated/ is committed source that only `make derive`, `make codegen` and `make regen` write: a
# test that wrote there (a regeneration into the checkout instead of tmp_path) would pass here and
# leave a dirty tree behind. The controller (not an xdist worker) records every file's bytes and
# time before the session and fails the session if any changed, appeared or vanished.
def _generated_snapshot() -> dict[str, tuple[int, str]]:
    return {str(p.relative_to(ROOT)): (p.stat().st_mtime_ns, hashlib.sha256(p.read_bytes()).hexdigest())
            for p in sorted((ROOT / "generated").rglob("*")) if p.is_file()}


def pytest_sessionstart(session):
    if not hasattr(session.config, "workerinput"):
        session.config._generated_before = _generated_snapshot()


def pytest_sessionfinish(session, exitstatus):
    before = getattr(session.config, "_generated_before", None)
    if before is None:
        return
    after = _generated_snapshot()
    changed = sorted(name for name in before.keys() | after.keys() if before.get(name) != after.get(name))
    if changed:
        writer = session.config.get_terminal_writer()
        writer.line()
        writer.line(
            f"the tests changed {len(changed)} file(s) under generated/ (bytes or time): "
            + ", ".join(changed[:10]), red=True)
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
