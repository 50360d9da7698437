"""The parameter file's check is the one gate of `make report`: it rejects in one line, with exit 2,
whatever the report could not be built from, and admits the paper's file."""
from __future__ import annotations

import subprocess
import sys

import pytest

import rimless


def _check(root, path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "report.check_params", str(path)], cwd=root,
                          capture_output=True, text=True, check=False)


def _edited(root, tmp_path, old: str, new: str, name: str = "bad.toml"):
    text = (root / "params" / "paper.toml").read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


@pytest.mark.parametrize("old, new, reason", [
    ("initial_error = 0.2 ", "initial_error = 1e-300", "INITIAL_ERROR_UNRESOLVED"),
    ("steps = 5 ", "steps = 1000000000", "PARAMS_FILE"),
    ("[model]", "[[model]]", "PARAMS_FILE"),
    ("[control]", "control = 5\n[controls]", "PARAMS_FILE"),
    ("t_set = 0.1 ", "t_set = 30.0", "SETTLING_TIME"),
    ("initial_error = 0.2 ", "initial_error = 2.0", "FLIGHT"),          # the simulated walk would fail
    ("u0 = 1.0 ", "u0 = -2.0", "BARRIER_AFTER_TORQUE"),  # the nonlinear walker cannot pass the barrier
])
def test_what_would_fail_later_is_one_line_with_exit_2(root, tmp_path, old, new, reason):
    proc = _check(root, _edited(root, tmp_path, old, new))
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1 and proc.stderr.rstrip().endswith(f"[{reason}]"), proc.stderr


def test_non_utf8_and_missing_files(root, tmp_path):
    bad = tmp_path / "latin1.toml"
    bad.write_bytes((root / "params" / "paper.toml").read_bytes().replace(b"kg", "kg \xb5".encode("latin-1")))
    for path in (bad, tmp_path / "absent.toml"):
        proc = _check(root, path)
        assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "[PARAMS_FILE]" in proc.stderr


def test_the_papers_file_and_a_unicode_comment_in_a_path_with_spaces_pass(root, tmp_path):
    path = _edited(root, tmp_path, "# total mass", "# μ, total mass", name="a file with spaces.toml")
    assert _check(root, root / "params" / "paper.toml").returncode == 0
    proc = _check(root, path)
    assert proc.returncode == 0, proc.stderr
    assert rimless.load_experiment(path).params == rimless.Params()
