"""Build and load the generated C library (generated/c/ → build/librimless.so).

This module holds the one compile command of the project; `make lib` calls it, and
rimless.analytic calls it on first use when the library is missing or older than its sources.
"""
from __future__ import annotations

import ctypes
import functools
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
C_DIR = ROOT / "generated" / "c"
LIBRARY = ROOT / "build" / "librimless.so"
CFLAGS = ("-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic", "-fPIC", "-pthread")
SOURCES = ("rimless.c", "rimless_casadi.c", "rimless_hybrid.c")


def compile_command(output: Path, extra_flags: tuple[str, ...] = ()) -> list[str]:
    cc = os.environ.get("CC", "gcc")
    return [cc, *CFLAGS, *extra_flags, "-shared", "-o", str(output),
            *(str(C_DIR / s) for s in SOURCES), "-lm"]


def build(output: Path = LIBRARY, extra_flags: tuple[str, ...] = ()) -> Path:
    """Compile the generated sources into a shared library; raise with gcc's output on failure."""
    output.parent.mkdir(parents=True, exist_ok=True)
    cmd = compile_command(output, extra_flags)
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"building {output} failed:\n{' '.join(cmd)}\n{proc.stderr}")
    return output


def _stale(lib: Path) -> bool:
    if not lib.exists():
        return True
    newest = max((C_DIR / s).stat().st_mtime for s in SOURCES + ("rimless.h", "rimless_casadi.h", "rimless_hybrid.h"))
    return lib.stat().st_mtime < newest


@functools.cache
def manifest() -> dict:
    return json.loads((C_DIR / "manifest.json").read_text())


@functools.cache
def path() -> Path:
    """The library's path, built first if it is missing or older than generated/c/."""
    lib = Path(os.environ.get("RIMLESS_LIBRARY", LIBRARY))
    if "RIMLESS_LIBRARY" not in os.environ and _stale(lib):
        build(lib)
    return lib


@functools.cache
def load() -> ctypes.CDLL:
    """The library, loaded with ctypes (rimless.analytic)."""
    return ctypes.CDLL(str(path()))


if __name__ == "__main__":
    path = build(Path(sys.argv[1]) if len(sys.argv) > 1 else LIBRARY)
    print(f"built {path}")
