#!/usr/bin/env python3
"""The `rimless` command, installed as a script by CMakeLists.txt (in place of pip's console
script, whose first line, ``import re``, loads enum and more before any rimless code can act).

Its first statements make Ctrl-C the command's one line and exit 130 with only what the
interpreter has already loaded (sys, os, the builtin _signal; the `signal` module would import
enum); then it loads rimless.cli, where rimless._interrupt.cli_startup does the same for
``python -m rimless``. A SIGINT is recorded as it arrives, so that one that the import turns into
another exception (numpy's ImportError) or swallows still ends as the one line and 130.
Importing this module does nothing: it acts only as the running script.
"""
import _signal  # type: ignore[import-not-found]  # builtin, already loaded; no stub in typeshed
import os
import sys

TYPE_CHECKING = False
if TYPE_CHECKING:
    from types import TracebackType

LINE = "rimless: INTERRUPTED: stopped by Ctrl-C (SIGINT)\n"   # rimless._interrupt's CLI line
_interrupted = False
_previous = sys.excepthook
_previous_unraisable = sys.unraisablehook


def _hook(kind: "type[BaseException]", value: BaseException, tb: "TracebackType | None") -> None:
    if not (_interrupted or issubclass(kind, KeyboardInterrupt)):
        _previous(kind, value, tb)
        return
    try:
        sys.stderr.write(LINE)
        sys.stderr.flush()
    except (OSError, ValueError, KeyboardInterrupt):   # a stderr that cannot take it changes no status
        pass
    os._exit(130)           # nothing was written to stdout yet; no further Ctrl-C can intervene


def _on_sigint(signum: int, frame: object) -> None:
    global _interrupted
    _interrupted = True
    raise KeyboardInterrupt


def _unraisable(arg: "sys.UnraisableHookArgs") -> None:
    # A KeyboardInterrupt raised where Python cannot raise it (a __del__ or a weakref callback run
    # by the garbage collector) would be printed ("Exception ignored in ...") and lost, and a
    # handler cannot raise it again (the hook's own frame would take it): the command ends here,
    # after the whole lines it has written (none, while it loads).
    if not issubclass(arg.exc_type, KeyboardInterrupt):
        _previous_unraisable(arg)
        return
    try:
        sys.stdout.flush()
    except (AttributeError, OSError, ValueError, KeyboardInterrupt):
        pass
    _hook(KeyboardInterrupt, KeyboardInterrupt(), None)


if __name__ == "__main__":
    sys.excepthook = _hook
    sys.unraisablehook = _unraisable
    # Only Python's own handler is replaced: a SIGINT ignored by the parent (SIG_IGN) stays so.
    if _signal.getsignal(_signal.SIGINT) is _signal.default_int_handler:
        _signal.signal(_signal.SIGINT, _on_sigint)
    from rimless.cli import main
    if _interrupted:        # a Ctrl-C the import swallowed: the command still stops
        _hook(KeyboardInterrupt, KeyboardInterrupt(), None)
    sys.exit(main())
