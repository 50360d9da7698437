"""`rimless fixed-point --walker`: a two-legged walker's gaits from the command line, equal to the
library's (`w.gaits()`, found without a guess), its variants by --model, every gait by --all, and
its refusals one line with exit 2."""
from __future__ import annotations

import json

import pytest

import rimless
from rimless import atlas
from rimless.cli import main


def _run(capsys, *argv) -> tuple[int, str, str]:
    try:
        code = main(list(argv))
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def test_the_compass_gait_prints_the_librarys_gait(capsys):
    code, out, _ = _run(capsys, "fixed-point", "--walker", "compass_gait", "--phi", "0.06")
    w = rimless.walker("compass_gait")
    g = w.gaits(w.Params(phi=0.06))[0]
    assert g.stable and g.name == "period_one"
    assert max(abs(a - b) for a, b in zip(g.state, atlas.seeded_gait(w, w.Params(phi=0.06)).state)) < 1e-10
    lines = dict(line.split(" ", 1) for line in out.splitlines() if not line.startswith("eigenvalue "))
    assert code == 0 and lines["walker"] == "compass_gait" and lines["gait"] == "period_one"
    assert lines["model"] == "passive" and "note" not in lines
    assert [float(lines[n]) for n in w.state] == list(g.state) and float(lines["period"]) == g.period
    eigenvalues = [complex(*map(float, line.split()[1:])) for line in out.splitlines() if line.startswith("eigenvalue ")]
    assert eigenvalues == list(g.eigenvalues) and lines["stable"] == str(g.stable)
    assert float(lines["phi"]) == 0.06 and float(lines["m_h"]) == 10.0


def test_the_simplest_walkers_two_gaits_as_json(capsys):
    found = {}
    for gait in ("long", "short"):
        code, out, _ = _run(capsys, "fixed-point", "--walker", "simplest_walker", "--gait", gait, "--json")
        found[gait] = json.loads(out)
        assert code == 0 and found[gait]["gait"] == gait and found[gait]["params"] == {"gamma": 0.009}
    g = rimless.walker("simplest_walker").gait(name="short")
    assert list(found["short"]["state"].values()) == list(g.state)
    assert [complex(e["real"], e["imag"]) for e in found["short"]["eigenvalues"]] == list(g.eigenvalues)
    assert found["long"]["stable"] is True and found["short"]["stable"] is False
    # Bhounsule et al.'s stable gait at gamma = 0.009 (tests/test_two_legged_walkers.py holds all digits).
    assert abs(found["long"]["state"]["theta"] - 0.200310900544287) < 1e-10
    assert abs(found["long"]["eigenvalues"][0]["imag"]) == pytest.approx(0.557598776679489, abs=1e-10)


def test_the_rimless_wheel_is_unchanged(capsys):
    """Without --walker (or with --walker rimless_wheel) fixed-point is the wheel's, as before."""
    code, plain, _ = _run(capsys, "fixed-point", "1", "0.1")
    code2, named, _ = _run(capsys, "fixed-point", "1", "0.1", "--walker", "rimless_wheel")
    assert code == code2 == 0 and plain == named and plain.startswith("thd_minus ")


@pytest.mark.parametrize("argv", [
    ("fixed-point", "--walker", "compass_gait", "--M", "3"),            # the wheel's parameter
    ("fixed-point", "--walker", "compass_gait", "--gamma", "0.01"),     # the other walker's
    ("fixed-point", "--walker", "simplest_walker", "--gait", "bogus"),
    ("fixed-point", "--walker", "simplest_walker", "1", "0.1"),
    ("fixed-point", "--walker", "simplest_walker", "--params", "params/paper.toml"),
    ("fixed-point", "--walker", "compass_posture"),
    ("fixed-point", "1", "0.1", "--gait", "long"),
    ("fixed-point", "--walker", "compass_gait", "--m", "x"),
    ("fixed-point", "--walker", "compass_gait", "--model", "nonlinear"),   # the wheel's, not its variant
    ("fixed-point", "1", "0.1", "--model", "passive"),                    # the compass gait's, not the wheel's
    ("fixed-point", "1", "0.1", "--all"),
    ("fixed-point", "--walker", "simplest_walker", "--all", "--gait", "long"),
])
def test_usage_refusals(capsys, argv):
    code, out, err = _run(capsys, *argv)
    assert code == 2 and out == "" and err.count("\n") == 1 and err.startswith("rimless: USAGE: ")


def test_a_bad_parameter_names_its_reason(capsys):
    code, out, err = _run(capsys, "fixed-point", "--walker", "compass_gait", "--m", "-1", "--json")
    assert code == 2 and err.startswith("rimless: PARAMETER_SIGN: ") and json.loads(out)["reason"] == "PARAMETER_SIGN"


def test_the_model_is_honoured_for_a_two_legged_walker(capsys):
    """compass_gait --model linear: the linearised walker's gait at Goswami's walker, period
    0.66319922 (not the passive one's 0.73434639)."""
    code, out, _ = _run(capsys, "fixed-point", "--walker", "compass_gait", "--model", "linear", "--json")
    found = json.loads(out)
    assert code == 0 and found["model"] == "linear" and abs(found["period"] - 0.66319922) < 1e-8
    w = rimless.walker("compass_gait")
    assert found["period"] == w.gaits(model="linear")[0].period
    code, out, _ = _run(capsys, "fixed-point", "--walker", "compass_gait", "--json")
    assert code == 0 and round(json.loads(out)["period"], 8) == 0.73434639


def test_all_prints_every_gait_with_its_stability(capsys):
    code, out, _ = _run(capsys, "fixed-point", "--walker", "compass_gait", "--m", "1", "--all", "--json")
    found = json.loads(out)
    w = rimless.walker("compass_gait")
    gaits = w.gaits(w.Params(m=1.0))
    assert code == 0 and [(f["gait"], f["stable"]) for f in found] == [(g.name, g.stable) for g in gaits]
    assert [(f["gait"], f["stable"]) for f in found] == [("period_one", True), ("period_one_short", False)]
    code, text, _ = _run(capsys, "fixed-point", "--walker", "compass_gait", "--m", "1", "--all")
    assert code == 0 and [line for line in text.splitlines() if line.startswith("stable ")] == ["stable True", "stable False"]


def test_the_default_gait_is_a_stable_one_or_says_it_is_not(capsys):
    """At m = 1 the default is the stable gait (the CLI printed the unstable one as the gait); where
    no gait is stable (a = 0.3, b = 0.7) the one printed carries a note saying so."""
    code, out, _ = _run(capsys, "fixed-point", "--walker", "compass_gait", "--m", "1", "--json")
    assert code == 0 and json.loads(out)["stable"] is True and "note" not in json.loads(out)
    code, out, _ = _run(capsys, "fixed-point", "--walker", "compass_gait", "--a", "0.3", "--b", "0.7")
    lines = dict(line.split(" ", 1) for line in out.splitlines() if not line.startswith("eigenvalue "))
    assert code == 0 and lines["stable"] == "False" and lines["note"].startswith("no stable gait")


def test_level_ground_is_refused_with_its_reason(capsys):
    code, out, err = _run(capsys, "fixed-point", "--walker", "compass_gait", "--phi", "0")
    assert code != 0 and out == "" and err.count("\n") == 1
    assert "NO_FIXED_POINT" in err or "DEGENERATE_GAIT" in err
