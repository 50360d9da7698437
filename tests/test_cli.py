"""The `rimless` command line: answers equal the library's, refusals are one line with exit 2."""
from __future__ import annotations

import csv
import io
import json
import math
import subprocess
import sys

import pytest

import rimless
from rimless import analytic, hybrid
from rimless.cli import main


def _run(capsys, *argv) -> tuple[int, str, str]:
    try:
        code = main(list(argv))
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def test_qbar_prints_the_library_value(capsys):
    code, out, _ = _run(capsys, "qbar", "1", "0.1")
    assert code == 0 and out == f"qbar {analytic.qbar(1.0, 0.1)!r}\n"


def test_json_answers_carry_inputs_and_reason(capsys):
    code, out, _ = _run(capsys, "fixed-point", "1", "0.1", "--json")
    got = json.loads(out)
    fp = hybrid.fixed_point(1.0, 0.1)
    assert code == 0 and got["reason"] == "OK" and got["u0"] == 1.0
    assert (got["thd_minus"], got["period"], got["qbar"], got["multiplier"]) == (fp.thd_minus, fp.period, fp.qbar,
                                                                                fp.multiplier)


@pytest.mark.parametrize("argv, reason", [
    (("check", "-2", "0.15"), "BARRIER_AFTER_TORQUE"),
    (("qbar", "1", "0.7"), "SETTLING_TIME"),
    (("qbar", "1", "0.1", "--phi", "0.5"), "SLOPE_BELOW_HALF_ALPHA"),
    (("floquet", "-30", "0.1"), None),       # the simulator's own reason
    (("qbar", "x", "0.1"), "USAGE"),
    (("qbar", "1"), "USAGE"),
    (("bogus",), "USAGE"),
    (("qbar", "1", "0.1", "--legs", "8", "--alpha", "0.7"), "USAGE"),
])
def test_refusals_are_one_line_with_exit_2(capsys, argv, reason):
    code, out, err = _run(capsys, *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("rimless: ")
    if reason:
        assert err.startswith(f"rimless: {reason}: ")


def test_check_ok_and_parameter_flags(capsys):
    assert _run(capsys, "check", "1", "0.1")[:2] == (0, "OK\n")
    code, out, _ = _run(capsys, "qbar", "1", "0.1", "--legs", "6", "--phi", "0.2")
    p = rimless.Params(alpha=2 * math.pi / 6, phi=0.2)
    assert code == 0 and float(out.split()[1]) == analytic.qbar(1.0, 0.1, p)


def test_params_file_is_read(capsys, root, tmp_path):
    text = (root / "params" / "paper.toml").read_text().replace("phi = 0.1 ", "phi = 0.15")
    f = tmp_path / "walker.toml"
    f.write_text(text)
    code, out, _ = _run(capsys, "qbar", "1", "0.1", "--params", str(f))
    assert code == 0 and float(out.split()[1]) == analytic.qbar(1.0, 0.1, rimless.Params(phi=0.15))


def test_sweep_is_a_csv_with_nan_and_reasons(capsys):
    code, out, _ = _run(capsys, "qbar", "0:2:5", "0.1:0.7:2")
    rows = list(csv.DictReader(io.StringIO(out)))
    assert code == 0 and len(rows) == 10
    for r in rows:
        u0, t_set = float(r["u0"]), float(r["t_set"])
        assert r["reason"] == analytic.check(u0, t_set)
        if r["reason"] == "OK":
            assert float(r["qbar"]) == analytic.qbar(u0, t_set)
        else:
            assert math.isnan(float(r["qbar"]))


def test_points_from_csv(capsys, tmp_path):
    f = tmp_path / "points.csv"
    f.write_text("u0,t_set\n1,0.1\n0.5,0.05\n")
    code, out, _ = _run(capsys, "floquet", "--points", str(f), "--json", "--no-progress")
    got = json.loads(out)
    assert code == 0 and [r["qbar"] for r in got] == [hybrid.qbar(1.0, 0.1),
                                                            hybrid.qbar(0.5, 0.05)]


def test_deadbeat_both_models(capsys):
    code, out, _ = _run(capsys, "deadbeat", "0.9")
    assert code == 0 and float(out.split()[1]) == analytic.deadbeat_u0(0.9)
    code, out, _ = _run(capsys, "deadbeat", "0.9", "--model", "nonlinear")
    u0 = float(out.split()[1])
    assert code == 0 and abs(hybrid.qbar(u0, 0.9, model="nonlinear")) < 1e-9


def test_help_states_units_and_module_entry_point():
    proc = subprocess.run([sys.executable, "-m", "rimless", "floquet", "--help"], capture_output=True, text=True, check=False)
    assert proc.returncode == 0
    for unit in ("u0 [N·m]", "t_set [s]", "[kg]", "[m/s^2]", "[rad]", "d [m]"):
        assert unit in proc.stdout, unit


def test_negative_values_and_sweeps_need_no_double_dash(capsys):
    code, out, _ = _run(capsys, "qbar", "-1:1:3", "0.1")
    rows = list(csv.DictReader(io.StringIO(out)))
    assert code == 0 and [float(r["u0"]) for r in rows] == [-1.0, 0.0, 1.0]
    assert float(rows[0]["qbar"]) == analytic.qbar(-1.0, 0.1)


def test_json_answers_and_refusals(capsys):
    code, out, _ = _run(capsys, "check", "1", "0.1", "--json")
    assert code == 0 and json.loads(out) == {"u0": 1.0, "t_set": 0.1, "reason": "OK"}
    code, out, err = _run(capsys, "check", "-2", "0.15", "--json")
    assert code == 2 and json.loads(out)["reason"] == "BARRIER_AFTER_TORQUE" and err.count("\n") == 1


@pytest.mark.parametrize("content, fragment", [
    ("u0,t_set\n1\n", "line 2"), ("u0,t_set\n1,abc\n", "line 2"), ("u0,t_set\n", "no points"),
    ("t_set\n0.1\n", "header row"), (b"u0,t_set\n\xff,1\n", "UTF-8"),
])
def test_bad_points_files_are_one_line(capsys, tmp_path, content, fragment):
    f = tmp_path / "points.csv"
    f.write_bytes(content if isinstance(content, bytes) else content.encode())
    code, _out, err = _run(capsys, "qbar", "--points", str(f))
    assert code == 2 and err.count("\n") == 1 and fragment in err and "Traceback" not in err


def test_points_with_a_byte_order_mark_and_values_together_refused(capsys, tmp_path):
    f = tmp_path / "points.csv"
    f.write_text("\ufeffu0,t_set\n1,0.1\n", encoding="utf-8")
    code, out, _ = _run(capsys, "qbar", "--points", str(f))
    assert code == 0 and float(next(iter(csv.DictReader(io.StringIO(out))))["qbar"]) == analytic.qbar(1.0, 0.1)
    assert _run(capsys, "qbar", "1", "0.1", "--points", str(f))[0] == 2


@pytest.mark.parametrize("argv", [("qbar", "1", "0.1", "--legs", "0"), ("qbar", "0:2:100000000000", "0.1")])
def test_bad_sizes_are_usage_errors(capsys, argv):
    code, _, err = _run(capsys, *argv)
    assert code == 2 and err.startswith("rimless: USAGE: ")


def test_a_model_only_params_file_is_enough(capsys, tmp_path):
    f = tmp_path / "walker.toml"
    f.write_text("[model]\nM = 2.0\nl = 1.0\ng = 9.81\nlegs = 6\nphi = 0.2\n")
    code, out, _ = _run(capsys, "qbar", "1", "0.1", "--params", str(f))
    p = rimless.Params(M=2.0, alpha=2 * math.pi / 6, phi=0.2)
    assert code == 0 and float(out.split()[1]) == analytic.qbar(1.0, 0.1, p)


def test_a_closed_pipe_ends_quietly():
    proc = subprocess.run(f"{sys.executable} -m rimless qbar 0:2:200000 0.1 | head -1", shell=True,
                          capture_output=True, text=True, check=False)
    assert proc.stdout == "u0,t_set,qbar,reason\n" and proc.stderr == ""
