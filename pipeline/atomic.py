"""Write a stage's outputs whole or not at all, so that generated/ is always a complete tree, old
or new, whenever another process (a build, a test, an editor) reads it, and whatever stops the
writer (an exception, Ctrl-C, SIGKILL).

Files are written to a temporary name beside their target and renamed over it. Directories are
built in a scratch directory beside their target and exchanged with it in one rename
(renameat2's RENAME_EXCHANGE on Linux); elsewhere the old directory is renamed aside first, which
leaves a window of a few microseconds without it. Scratch left by a killed writer is removed by the
next run and ignored by git.
"""
from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import functools
import os
import shutil
import signal
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path

SCRATCH_PREFIX = ".scratch-"   # .gitignore lists generated/*/.scratch-*
# The scratch directories being written now (removed by `exit_on_interrupt`'s handler).
_ACTIVE: set[Path] = set()


def exit_on_interrupt() -> None:
    """Make Ctrl-C (and SIGTERM) stop the stage at once: remove its scratch and exit with 130.

    A stage cannot rely on KeyboardInterrupt: CasADi checks for a pending signal inside its long
    C++ calls and turns it into an exception of its own, which the building code may meet as an
    ordinary failure (SIGINT then left codegen running to the end). What was committed is never
    touched before the final rename, so stopping anywhere leaves it whole.
    """
    def stop(signum: int, frame: object) -> None:
        for scratch in list(_ACTIVE):
            shutil.rmtree(scratch, ignore_errors=True)
        os._exit(128 + signum)
    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGTERM, stop)


def replace_files(directory: Path, texts: Mapping[str, str]) -> list[Path]:
    """Write each `name: text` into `directory`, each file atomically, in the mapping's order (put
    the file that records the stage's inputs last: until it is written the stage reads as stale)."""
    directory.mkdir(parents=True, exist_ok=True)
    remove_scratch(directory)
    written = []
    for name, text in texts.items():
        target = directory / name
        written.append(target)
        if _same_text(target, text):
            continue   # left as it is, time included, so that make and CMake rebuild nothing from it
        fd, tmp = tempfile.mkstemp(prefix=f"{SCRATCH_PREFIX}{name}.", dir=directory)
        try:
            with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
                f.write(text)
            os.chmod(tmp, 0o644)
            os.replace(tmp, target)
        except BaseException:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
            raise
    return written


def _same_text(path: Path, text: str) -> bool:
    try:
        return path.read_bytes() == text.encode("utf-8")
    except OSError:
        return False


def _keep_times_of_unchanged(new: Path, old: Path) -> None:
    """Give each file of the tree `new` that is byte-identical to its namesake in `old` the old
    one's times: a regeneration that changes one file then rebuilds only what depends on it."""
    if not old.is_dir():
        return
    for path in new.rglob("*"):
        before = old / path.relative_to(new)
        if path.is_file() and before.is_file() and path.stat().st_size == before.stat().st_size \
                and path.read_bytes() == before.read_bytes():
            st = before.stat()
            os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))


def remove_scratch(directory: Path) -> None:
    """Remove what an earlier, killed writer left in `directory`."""
    if directory.is_dir():
        for leftover in directory.glob(SCRATCH_PREFIX + "*"):
            if leftover.is_dir():
                shutil.rmtree(leftover, ignore_errors=True)
            else:
                with contextlib.suppress(FileNotFoundError):
                    leftover.unlink()


@contextlib.contextmanager
def replaced_directories(parent: Path, names: tuple[str, ...]) -> Iterator[Path]:
    """Yield a scratch directory beside parent/<name>...; write parent/<name> as scratch/<name>.
    On success each is swapped into place, in the order given (put the one holding the record of
    the stage's inputs last), and the old trees are removed. On any exception, KeyboardInterrupt
    included, the scratch is removed and parent/ is left as it was."""
    parent.mkdir(parents=True, exist_ok=True)
    remove_scratch(parent)
    scratch = Path(tempfile.mkdtemp(prefix=SCRATCH_PREFIX, dir=parent))
    _ACTIVE.add(scratch)
    try:
        yield scratch
        for name in names:
            if not (scratch / name).is_dir():
                raise RuntimeError(f"the stage wrote no {name}/ into its scratch directory")
        for name in names:
            _keep_times_of_unchanged(scratch / name, parent / name)
        for name in names:
            _swap_into_place(scratch / name, parent / name)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
        _ACTIVE.discard(scratch)


_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


@functools.cache
def _renameat2():
    libc = ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)
    try:
        f = libc.renameat2
    except AttributeError:
        return None
    f.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    f.restype = ctypes.c_int
    return f


def _swap_into_place(new: Path, target: Path) -> None:
    """Put directory `new` at `target`; the old target ends up at `new`'s path (then removed with
    the scratch)."""
    if not target.exists():
        os.rename(new, target)
        return
    exchange = _renameat2() if os.name == "posix" else None
    if exchange is not None and exchange(_AT_FDCWD, os.fsencode(new), _AT_FDCWD, os.fsencode(target),
                                         _RENAME_EXCHANGE) == 0:
        return
    # No atomic exchange here (another OS, or a file system without it): rename aside, then in.
    aside = new.with_name(new.name + ".old")
    os.rename(target, aside)
    os.rename(new, target)
    os.rename(aside, new)
