"""Ctrl-C at any moment of a CLI command, start-up included (issue #30 item 5): exit 130, one line.

Before, a SIGINT in the first 0.6 s (while numpy, the C library and rimless load, before
rimless.cli.main could catch it) printed a traceback; and one that came after the answer, while
the interpreter shut down, killed the process by the signal (status -2) with the answer printed.
Now the `rimless` command is the package's own launcher (rimless/_launcher.py, installed as a
script by CMakeLists.txt in place of pip's console script, whose first line imports re and enum):
its first statements make a Ctrl-C its one line and 130 before anything is imported, and record
the SIGINT, so that one an import turns into another exception (numpy's ImportError), swallows,
or raises where Python cannot raise it (a __del__: "Exception ignored in ...") ends the same way.
rimless._interrupt.cli_startup, rimless/__init__.py's first statement, does the same for
``python -m rimless``. The command ignores Ctrl-C once its whole answer is written (exit 0).

What no script can reach: the interpreter's own start (site.py and its .pth files, the editable
install's finder), before the launcher's first statement. Measured on the 2-core VM under the
other agents' load (load average 5 to 6): from Popen's return to the launcher's first statement,
median 23 ms, 90th percentile 25 to 31 ms, the slowest of 60 46 ms. A SIGINT at 0.03 s landed
there for 5 of 20 and 25 of 30 processes (two sweeps): "Fatal Python error: init_import_site"
(exit 1), a KeyboardInterrupt at the launcher's line 0 (the signal pending before its first
bytecode; exit by the signal, -2), or death by the signal before Python set its handler (-2, no
output). So 0.03 s is not claimed. With this launcher, the two commands alike: 80 of 80 gave the line
at 0.04 s, at 0.05 s and at 0.07 s (at 0.04 s before, 18 of 20: the other two in site.py).
Before the launcher's unraisable hook, 1 of 60 at 0.07 s printed a traceback through its SIGINT
handler before the line: a KeyboardInterrupt a finaliser could not raise.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

RIMLESS = Path(sys.executable).parent / "rimless"
LAUNCHER = Path(__file__).resolve().parent.parent / "rimless" / "_launcher.py"
COMMANDS = {
    "qbar": ["qbar", "1", "0.1"],
    "floquet sweep": ["floquet", "-4:4:3000", "0:0.68:3000"],      # minutes of work: never done in time
}
LINE = "rimless: INTERRUPTED: stopped by Ctrl-C (SIGINT)\n"
# 0.05 s and 0.07 s land in the launcher's imports (the import system finding rimless, numpy
# loading); 0.2 to 0.8 s in numpy, CasADi, the C library and the command's work.
DELAYS = [0.05, 0.07, 0.2, 0.4, 0.8]


def _interrupt_at(args: list[str], delay: float) -> tuple[int, str, str]:
    proc = subprocess.Popen([str(RIMLESS), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    return proc.returncode, out, err


@pytest.mark.parametrize("delay", DELAYS)
@pytest.mark.parametrize("command", list(COMMANDS))
def test_ctrl_c_at_any_moment_exits_130_with_one_line(command, delay):
    code, out, err = _interrupt_at(COMMANDS[command], delay)
    if code == 0 and command == "qbar":
        # The answer was complete before the signal: a Ctrl-C then changes nothing.
        assert err == "" and out.startswith("qbar 0.76076095402961"), (out, err)
        return
    assert (code, err) == (130, LINE), (code, out, err[-600:])
    if command == "qbar":
        assert out == ""
    else:   # a sweep streams its rows: what it wrote before the signal is whole rows, nothing cut
        assert out == "" or out.endswith("\n"), out[-200:]
        assert all(line.count(",") == 4 for line in out.splitlines()), out[-400:]


def test_a_library_user_keeps_pythons_own_ctrl_c():
    """cli_startup acts in the `rimless` command only: a script that imports rimless still gets
    KeyboardInterrupt (its traceback, its exit by the signal)."""
    script = "import rimless, time, sys; print('ready', flush=True); time.sleep(60)"
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline() == "ready\n"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == -signal.SIGINT and "KeyboardInterrupt" in err and "Traceback" in err, err


def test_the_installed_command_is_the_launcher():
    """`rimless` on PATH is rimless/_launcher.py as CMakeLists.txt installs it (its shebang the
    installing Python), not pip's console script, which imports re (and with it enum) first."""
    installed = RIMLESS.read_text(encoding="utf-8").splitlines(keepends=True)
    source = LAUNCHER.read_text(encoding="utf-8").splitlines(keepends=True)
    assert installed[0].startswith("#!") and "python" in installed[0], installed[0]
    assert Path(installed[0][2:].split()[0]).resolve() == Path(sys.executable).resolve(), installed[0]
    assert installed[1:] == source[1:]
    assert os.access(RIMLESS, os.X_OK)


# What the SIGINT handlers must survive: an import that turns the KeyboardInterrupt into another
# exception (numpy's extension loading reports one as "ImportError: ... failed to import"), one
# that swallows it, and one raised where Python cannot raise it (a __del__ run by the garbage
# collector: "Exception ignored in ...", and the import goes on). Each is played by a stand-in
# rimless.cli that sends itself the SIGINT.
MAIN = """
def main():
    print("answer")
    return 0
"""
CAUGHT = """import os, signal, time
try:
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(5)
except KeyboardInterrupt:
    {}
"""
IN_IMPORT = {
    "converted": CAUGHT.format('raise ImportError("numpy._core.multiarray failed to import") from None') + MAIN,
    "swallowed": CAUGHT.format("pass") + MAIN,
    "unraisable": """import os, signal, time
class Finalised:
    def __del__(self):
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(5)
Finalised()
""" + MAIN,
}


@pytest.mark.parametrize("case", list(IN_IMPORT))
def test_the_launcher_ends_a_sigint_an_import_turned_into_something_else_as_its_line(tmp_path, case):
    # A stand-in rimless.cli, found without site-packages (python -S), so that the checkout's
    # rimless stays out of it: only the launcher's own handling is at work.
    (tmp_path / "rimless").mkdir()
    (tmp_path / "rimless" / "__init__.py").write_text("")
    (tmp_path / "rimless" / "cli.py").write_text(IN_IMPORT[case])
    proc = subprocess.run([sys.executable, "-S", str(LAUNCHER)], capture_output=True, text=True, timeout=60,
                          env={**os.environ, "PYTHONPATH": str(tmp_path)}, check=False)
    assert (proc.returncode, proc.stdout, proc.stderr) == (130, "", LINE)


@pytest.mark.parametrize("case", ["converted", "unraisable"])
def test_cli_startup_ends_a_sigint_an_import_turned_into_something_else_as_its_line(case):
    """`python -m rimless` has no launcher: rimless._interrupt.cli_startup (run by `import
    rimless` in the command's process, here one whose argv[0] is rimless) records the SIGINT."""
    script = "import sys\nsys.argv[0] = 'rimless'\nimport rimless\n" + IN_IMPORT[case]
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60, check=False)
    assert (proc.returncode, proc.stdout, proc.stderr) == (130, "", LINE)


def test_a_sigint_ignored_by_the_parent_stays_ignored():
    """A command started with SIGINT ignored (a background job of a shell script) keeps it so:
    neither the launcher nor cli_startup installs a handler over SIG_IGN."""
    # The shell's `trap '' INT` sets SIG_IGN, which exec keeps.
    proc = subprocess.Popen(["sh", "-c", 'trap "" INT; exec "$0" "$@"', str(RIMLESS), *COMMANDS["qbar"]],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert (proc.returncode, err) == (0, ""), err[-600:]
    assert out.startswith("qbar 0.76076095402961"), out
