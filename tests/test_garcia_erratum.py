"""Garcia et al. (1998)'s Table 1 erratum, as the simplest walker's derivation records it
(walkers/simplest_walker/derivation/errata.py → generated/simplest_walker/errata.json): the entry
against the library's gaits and the independent SciPy model, and the docs page's numbers against the
entry. The derivation itself (τ0 and Θ0 by SymPy, Θ1 extrapolated) reruns in the second tier."""
from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

import rimless
from verify import two_legged_scipy as ref

ROOT = Path(__file__).resolve().parent.parent
ERRATA = ROOT / "generated" / "simplest_walker" / "errata.json"
MISS = "(theta* - printed law) / gamma"


def _entries() -> list[dict]:
    return json.loads(ERRATA.read_text(encoding="utf-8"))["errata"]


def _long_theta1() -> dict:
    (entry,) = [e for e in _entries() if e["result"] == "long gait Theta1"]
    return entry


def test_the_one_table_erratum_is_the_long_gaits_theta1():
    """Only the long gait's Θ1 disagrees; its printed value is the table's (the SciPy model's own
    transcription of it agrees), and it misses the derived one by far more than both digits."""
    assert [(e["equation"], e["result"], e["kind"]) for e in _entries()] == [
        ("Table 1 (Appendix A.2)", "long gait Theta1", "table value")]
    e = _long_theta1()
    assert float(e["printed"]) == ref.GARCIA_TABLE1["long"]["Theta1"]
    assert abs(float(e["printed"]) - float(e["derived"])) > 1e3 * (float(e["uncertainty"])
                                                                  + ref.GARCIA_TABLE1_RESOLUTION)
    assert float(e["uncertainty"]) < 1e-6 and "not a closed form" in e["method"]


def test_the_counterexample_is_the_librarys_gait():
    """At the counterexample's slope the library's simplest walker (its generated C route) has the
    recorded θ*, and with the printed row the law misses it by the recorded amount."""
    e = _long_theta1()
    c = e["counterexample"]
    gamma = float(c["gamma"])
    seed = ref.simplest_guess(gamma, "long")
    found = rimless.walker("simplest_walker").hybrid.fixed_point(tuple(seed), rimless.walker("simplest_walker")
                                                                  .Params(gamma=gamma))
    assert found.state[0] == pytest.approx(float(c["theta*"]), abs=2e-11)
    row = ref.GARCIA_TABLE1["long"]
    law = row["Theta0"] * gamma ** (1 / 3) + row["Theta1"] * gamma
    assert law == pytest.approx(float(c["printed law"]), abs=1e-11)
    assert (found.state[0] - law) / gamma == pytest.approx(float(c[MISS]), abs=2e-5)


def test_the_derived_theta1_is_the_scipy_models_limit():
    """The independent SciPy model (verify/, which reads nothing of the derivation): its gaits at
    γ = 1e-5 and 1e-4, (θ* - Θ0 γ^(1/3)) / γ = Θ1 + Θ2 γ^(2/3) + ..., extrapolated linearly in
    γ^(2/3) (the next term leaves about 1e-6 there), give the recorded Θ1."""
    slopes = np.array([1e-5, 1e-4])
    theta0 = ref.small_slope_theta0("long")
    scaled = [(ref.simplest_fixed_point(g, "long").state[0] - theta0 * g ** (1 / 3)) / g for g in slopes]
    x = slopes ** (2 / 3)
    intercept = scaled[0] - x[0] * (scaled[1] - scaled[0]) / (x[1] - x[0])
    assert intercept == pytest.approx(float(_long_theta1()["derived"]), abs=3e-6)


def test_the_docs_page_states_the_files_numbers():
    """docs/errata.md's Table 1 item holds no number of its own: printed, derived, uncertainty,
    slope and miss are the entry's, as written in errata.json."""
    text = (ROOT / "docs" / "errata.md").read_text(encoding="utf-8")
    item = next(line for line in text.split("\n- ")[1:] if line.startswith("**Table 1, long gait Θ1**"))
    e = _long_theta1()
    c = e["counterexample"]
    wanted = [e["printed"], e["derived"], e["uncertainty"], c["gamma"], c[MISS]]
    stated = re.findall(r"[-−]?\d[\d.e+-]*\d", item.replace("−", "-").replace("Θ1", ""))
    assert stated == [w.replace("−", "-") for w in wanted], stated


@pytest.mark.pipeline
def test_the_derivation_agrees_with_the_rest_of_the_table():
    """The derivation rerun: τ0 and Θ0 of both gaits (SymPy) and the short gait's Θ1 (extrapolated)
    agree with Table 1 within its printed digits and the extrapolation's uncertainty; the entry is
    what the module writes."""
    from walkers.simplest_walker.derivation import errata
    for gait, row in errata.PRINTED_TABLE1.items():
        lead = errata.leading_order(gait)
        tau0 = math.pi if row["tau0"] == "pi" else float(row["tau0"])
        assert abs(float(lead["tau0"]) - tau0) <= errata.PRINTED_RESOLUTION
        assert abs(float(lead["Theta0"]) - float(row["Theta0"])) <= errata.PRINTED_RESOLUTION
        assert float(lead["Theta0"]) == pytest.approx(math.tanh(float(lead["tau0"]) / 2) ** (2 / 3), abs=1e-15)
    short = errata.small_slope_law("short")
    assert abs(short["Theta1"] - float(errata.PRINTED_TABLE1["short"]["Theta1"])) <= (
        errata.PRINTED_RESOLUTION + short["Theta1_uncertainty"])
    assert errata.errata() == _entries()
