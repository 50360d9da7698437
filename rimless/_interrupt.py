"""Ctrl-C through CasADi: a KeyboardInterrupt that reaches the caller, never a verdict.

CasADi checks for Python signals inside its integrators and solvers. When Ctrl-C arrives there,
Python's handler raises KeyboardInterrupt inside CasADi's callback, and CasADi turns it into its
own failure: a RuntimeError ("rhs failed: KeyboardInterrupt"), or, where the failure is an
ordinary answer (a rootfinder with error_on_fail off, IPOPT's user stop), a normal return with a
wrong result. Either would become a GaitError, a NaN or a design. So every call into CasADi runs
inside `guard()`: on the main thread (the one Python delivers signals to) it wraps the SIGINT
handler to record what the handler raises (KeyboardInterrupt, by default) before CasADi sees it,
and `check()`, the guard's exit and `casadi_errors` raise it again wherever one is recorded. A
handler of the caller's that raises nothing records nothing: the call goes on as without rimless.
While an interrupt is pending, the main thread's writes to stderr are dropped, so that CasADi's
echo of it ("rhs failed: KeyboardInterrupt") does not add lines to the one the caller prints.
"""
from __future__ import annotations

import itertools
import os
import signal
import sys
import threading
from typing import Any, Self, TextIO

# The CLI's one line on Ctrl-C ("rimless: INTERRUPTED: stopped by Ctrl-C (SIGINT)"), exit 130.
CLI_REASON, CLI_MESSAGE, CLI_STATUS = "INTERRUPTED", "stopped by Ctrl-C (SIGINT)", 130

_pending: BaseException | None = None   # what the SIGINT handler raised during a guarded call
_depth = 0              # nesting of guard() on the main thread
_previous: Any = None   # the SIGINT handler guard() wrapped
_stderr: TextIO | None = None


def _handler(signum: int, frame: Any) -> None:
    global _pending, _stderr
    try:
        _previous(signum, frame)       # Python's default raises KeyboardInterrupt
    except BaseException as exc:
        # Recorded before CasADi can swallow it. A handler that returns raised nothing: nothing
        # is recorded, and the call goes on, as without rimless.
        _pending = exc
        # Only inside a guarded call (a SIGINT in guard's own entry or exit, at depth 0, has no
        # __exit__ left to unmute stderr).
        if _depth > 0 and _stderr is None and sys.stderr is not None:
            _stderr = sys.stderr
            sys.stderr = _Muted(_stderr)   # type: ignore[assignment]
        raise


class _Muted:
    """stderr, without the main thread's writes while an interrupt is pending."""

    def __init__(self, stream: TextIO):
        self._stream = stream

    def write(self, text: str) -> int:
        if _pending is not None and threading.current_thread() is threading.main_thread():
            return len(text)
        return self._stream.write(text)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


def interrupted() -> bool:
    """Whether the SIGINT handler raised during the current guarded call (CasADi may have
    swallowed it into a failure or an ordinary-looking return)."""
    return _pending is not None


def check() -> None:
    """Raise what the SIGINT handler raised (KeyboardInterrupt), if `interrupted()`."""
    if _pending is not None:
        raise _pending.with_traceback(None) from None


class guard:
    """Context manager around a call into CasADi (cheap when nested: only the outermost one on
    the main thread wraps the handler, and it restores the handler and stderr on exit)."""

    __slots__ = ("_active",)

    def __enter__(self) -> Self:
        global _depth, _previous
        self._active = threading.current_thread() is threading.main_thread()
        if not self._active:
            return self
        if _depth == 0:
            current = signal.getsignal(signal.SIGINT)
            # Only a Python handler is wrapped: SIG_IGN and SIG_DFL keep their meaning.
            if callable(current) and current is not _handler:
                _previous = current
                signal.signal(signal.SIGINT, _handler)
            else:
                _previous = None
        _depth += 1
        return self

    def __exit__(self, *exc: object) -> None:
        global _depth, _previous, _pending, _stderr
        if not self._active:
            return
        _depth -= 1
        if _depth == 0:
            if _previous is not None:
                signal.signal(signal.SIGINT, _previous)
                _previous = None
            if _stderr is not None:
                sys.stderr = _stderr
                _stderr = None
            raised, _pending = _pending, None
            # A Ctrl-C CasADi swallowed: whatever the call returned or raised instead (a
            # GaitError, a failed solve), the caller gets the interrupt.
            if raised is not None and not (isinstance(exc[1], BaseException) and isinstance(exc[1], type(raised))):
                raise raised.with_traceback(None) from None


def release() -> None:
    """Forget a pending interrupt and unmute stderr, whatever guard() left: what the command line
    calls before its one line on Ctrl-C, so that a SIGINT that landed inside a guard's own entry
    or exit (which then never finished) cannot swallow that line."""
    global _depth, _previous, _pending, _stderr
    if threading.current_thread() is not threading.main_thread():
        return
    if _previous is not None and signal.getsignal(signal.SIGINT) is _handler:
        signal.signal(signal.SIGINT, _previous)
    if _stderr is not None:
        sys.stderr = _stderr
    _depth, _previous, _pending, _stderr = 0, None, None, None


_cli_process = False    # whether this process is the `rimless` command (cli_startup)
_cli_sigint = False     # whether a SIGINT reached the `rimless` command (cli_startup's handler)


def cli_answered() -> None:
    """The `rimless` command has written and flushed its whole answer: a Ctrl-C from here on
    changes nothing (exit 0), where it would otherwise kill the interpreter as it shuts down
    (Python restores SIGINT's default action there). No-op when main() is called in-process."""
    if _cli_process:
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _cli_is_starting() -> bool:
    """Whether this process is the `rimless` command starting: its launcher (argv[0] named
    rimless, rimless/_launcher.py as installed) or ``python -m rimless`` (argv[0] is "-m" while
    the module is found)."""
    argv0 = sys.argv[0] if sys.argv else ""
    if os.path.basename(argv0) == "rimless":
        return True
    orig = list(getattr(sys, "orig_argv", []))
    return argv0 == "-m" and any(a == "-m" and b in ("rimless", "rimless.cli") for a, b in itertools.pairwise(orig))


def cli_startup() -> None:
    """In the `rimless` command's process only (never a library user's): a Ctrl-C that arrives
    while the package loads, before rimless.cli.main catches it, ends the process with the CLI's
    one line and exit 130 instead of a traceback. Called first thing by rimless/__init__.py.

    The SIGINT is recorded as it arrives (Python's handler wrapped, as guard() does), so that
    whatever uncaught exception follows it ends the same way: the KeyboardInterrupt, or what an
    import made of it (numpy reports a KeyboardInterrupt in its extension's loading as an
    ImportError)."""
    global _cli_process
    if not _cli_is_starting():
        return
    _cli_process = True
    previous = sys.excepthook

    def hook(kind: type[BaseException], value: BaseException, tb: Any) -> None:
        if not (_cli_sigint or issubclass(kind, KeyboardInterrupt)):
            previous(kind, value, tb)
            return
        release()
        try:
            print(f"rimless: {CLI_REASON}: {CLI_MESSAGE}", file=sys.stderr, flush=True)
        except (OSError, ValueError, KeyboardInterrupt):
            pass
        os._exit(CLI_STATUS)    # nothing was written to stdout yet; no further Ctrl-C can intervene

    previous_unraisable = sys.unraisablehook

    def unraisable(arg: Any) -> None:
        # A KeyboardInterrupt raised where Python cannot raise it (a __del__ or a weakref callback
        # run by the garbage collector) would be printed ("Exception ignored in ...") and lost, and
        # a handler cannot raise it again (the hook's own frame would take it): the command ends
        # here, after the whole lines it has written (none, while it loads).
        if not issubclass(arg.exc_type, KeyboardInterrupt):
            previous_unraisable(arg)
            return
        try:
            sys.stdout.flush()
        except (AttributeError, OSError, ValueError, KeyboardInterrupt):
            pass
        hook(KeyboardInterrupt, KeyboardInterrupt(), None)

    sys.excepthook = hook
    sys.unraisablehook = unraisable
    handler = signal.getsignal(signal.SIGINT)
    # Only a Python handler is wrapped (Python's own, or the launcher's): SIG_IGN keeps its meaning.
    if callable(handler):
        def record(signum: int, frame: Any) -> None:
            global _cli_sigint
            _cli_sigint = True
            handler(signum, frame)

        signal.signal(signal.SIGINT, record)
