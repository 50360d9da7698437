"""The parameters, defined once (walkers/rimless_wheel/derivation/symbols.py PARAMETER_TABLE), and the combined wheel's
optional contact spacing d with its per-contact flight check."""
from __future__ import annotations

import dataclasses
import json
import math

import pytest
import sympy as sp

import rimless
from rimless import analytic, hybrid
from rimless.params import PARAMETER_NAMES, PARAMETER_TABLE, slope_range


def test_every_stage_reads_the_one_table(root):
    """derived.json, the manifest, the C struct, Params, the params file schema and the CLI all
    carry the derivation's table, in its order."""
    from walkers.rimless_wheel.derivation.symbols import PARAMETER_TABLE as DERIVED_TABLE
    names = [str(row[0]) for row in DERIVED_TABLE]
    derived = json.loads((root / "generated" / "rimless_wheel" / "derived.json").read_text())["parameters"]
    assert [p["name"] for p in derived] == names == list(PARAMETER_NAMES) == [p["name"] for p in PARAMETER_TABLE]
    assert [p["unit"] for p in derived] == [row[1] for row in DERIVED_TABLE]
    header = (root / "generated" / "rimless_wheel" / "c" / "rimless.h").read_text()
    struct = header[header.index("typedef struct"):header.index("} rimless_params;")]
    assert [line.split()[1].rstrip(";") for line in struct.splitlines() if line.strip().startswith("double")] == names
    assert [f.name for f in dataclasses.fields(rimless.Params)] == names
    from rimless import cli
    usage = cli.parser().parse_args(["qbar", "1", "0.1", *[f"--{n}={v}" for n, v in
                                                           zip(names, (2.0, 0.5, 3.0, 0.6, 0.1, 0.2))]])
    assert [getattr(usage, n) for n in names] == [2.0, 0.5, 3.0, 0.6, 0.1, 0.2]


def test_slope_range_is_the_derivations_eq_12():
    from walkers.rimless_wheel.derivation.passive import slope_domain
    from walkers.rimless_wheel.derivation.symbols import alpha
    exact = sp.lambdify(alpha, slope_domain(), "mpmath")
    for a in (0.2, math.pi / 4, 1.2, math.pi / 2):
        assert slope_range(a) == pytest.approx([float(v) for v in exact(a)], rel=1e-15)
    for bad, reason in ((0.0, "ALPHA_POSITIVE"), (2.0, "ALPHA_AT_MOST_RIGHT_ANGLE"), (math.inf, "NONFINITE_INPUT")):
        with pytest.raises(rimless.GaitError) as err:
            slope_range(bad)
        assert err.value.reason == reason


def test_contact_reactions_are_the_two_wheel_balance():
    """The derivation's per-contact reactions share the total and carry the torque's couple."""
    from walkers.rimless_wheel.derivation import model
    from walkers.rimless_wheel.derivation.symbols import d, u
    rear, fore = model.contact_reactions()
    total = model.total_normal_reaction()
    assert sp.simplify(rear + fore - total) == 0
    assert sp.simplify((rear - fore) * d / 2 - u) == 0
    assert model.normal_reaction().subs(d, 0) == total


def test_spacing_defaults_to_not_given_and_changes_nothing_then():
    assert rimless.Params().d == 0.0
    far = rimless.Params(d=1e6)   # contacts so far apart that the couple moves no load
    assert hybrid.qbar(1.0, 0.1, far) == pytest.approx(hybrid.qbar(1.0, 0.1), abs=1e-15)
    assert analytic.qbar_nonlinear(1.0, 0.1, far) == analytic.qbar_nonlinear(1.0, 0.1)
    with pytest.raises(rimless.GaitError) as err:
        rimless.Params(d=-0.1)
    assert err.value.reason == "SPACING_NONNEGATIVE"


def _smallest_fore_reaction(u0: float, t_set: float) -> float:
    """min over the torque phase of N/2 - u0/d·d, i.e. of N/2 - u0 (per unit 1/d), from the
    CVODES trajectory of the gait with the total reaction lambdified from the derivation; the fore
    contact lifts off where N/2 < u0/d somewhere in the torque phase."""
    from walkers.rimless_wheel.derivation import model
    from walkers.rimless_wheel.derivation.symbols import M, alpha, g, l, phi, thd, theta, u
    total = sp.lambdify((theta, thd, u, M, l, g, alpha, phi), model.total_normal_reaction(), "math")
    p = rimless.Params()
    fp = hybrid.fixed_point(u0, t_set, p, integrator="cvodes")
    sim = hybrid.simulate(fp.thd_plus, u0, t_set, 1, p, trajectory=True)
    torque = sim.t <= t_set
    half = [total(th, w, u0, p.M, p.l, p.g, p.alpha, p.phi) / 2 for th, w in zip(sim.theta[torque], sim.thd[torque])]
    return min(half)


@pytest.mark.parametrize("u0", [1.0, 1.5])
def test_the_fore_contact_lifts_off_while_the_total_reaction_stays_positive(u0):
    """Each route and the closed form say FLIGHT exactly where the fore wheel's reaction
    N/2 - u0/d turns negative in the torque phase, although N itself stays positive."""
    t_set = 0.1
    half = _smallest_fore_reaction(u0, t_set)
    assert half > 0                                  # the total reaction alone admits the gait
    d_star = u0 / half                               # the spacing below which the fore wheel lifts
    for d, walks in ((1.05 * d_star, True), (0.95 * d_star, False)):
        p = rimless.Params(d=d)
        verdicts = [analytic.check_nonlinear(u0, t_set, p) == "OK"]
        for integrator in hybrid.INTEGRATORS:
            try:
                hybrid.fixed_point(u0, t_set, p, integrator=integrator)
                verdicts.append(True)
            except rimless.GaitError as exc:
                assert exc.reason == "FLIGHT"
                verdicts.append(False)
        assert verdicts == [walks] * 3, (d, d_star, verdicts)


def test_the_params_file_takes_the_spacing(root, tmp_path):
    text = (root / "params" / "paper.toml").read_text()
    f = tmp_path / "spaced.toml"
    f.write_text(text.replace("phi = 0.1 ", "phi = 0.1\nd = 0.4 "))
    assert rimless.load_params(f).d == 0.4
    f.write_text(text.replace("phi = 0.1 ", "phi = 0.1\nd = -1.0 "))
    with pytest.raises(rimless.GaitError) as err:
        rimless.load_params(f)
    assert err.value.reason == "SPACING_NONNEGATIVE"
    assert rimless.load_params(root / "params" / "paper.toml").d == 0.0   # not given: the paper's model


def test_the_cli_takes_the_spacing(capsys):
    from rimless import cli
    assert cli.main(["floquet", "1.5", "0.1", "--d", "0.05"]) == 2
    assert capsys.readouterr().err.startswith("rimless: FLIGHT:")
    assert cli.main(["floquet", "1.0", "0.1", "--d", "10", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["qbar"] == pytest.approx(hybrid.qbar(1.0, 0.1), abs=1e-15)
