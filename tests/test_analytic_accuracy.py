"""The generated C against mpmath at 50 digits, per function, over the valid domain and its edges.

Tolerance 1e-13 (relative where |value| >= 1, absolute below), as the issue sets. The measured
maxima are around 1e-15: the margin covers other compilers and libm versions, not our own noise.
"""
from __future__ import annotations

import pytest

from verify.accuracy import REFERENCES, TOLERANCE, accuracy_table, conditioning_near_deadbeat


@pytest.fixture(scope="module")
def table():
    return accuracy_table()


@pytest.mark.parametrize("name", [*REFERENCES, "qbar_gradient"])
def test_generated_c_matches_mpmath(table, name):
    row = table[name]
    assert row["points"] > 0
    assert row["max_error"] <= TOLERANCE, row


@pytest.mark.parametrize("name", ["eta", "F_coefficients", "F_min", "G", "dG_dtset"])
def test_small_tset_forms_keep_relative_accuracy(table, name):
    """The cosh - 1 = 2 sinh² rewrites keep every digit down to T_set = 1e-8 s."""
    assert table[name]["max_relative_error"] <= TOLERANCE, table[name]


def test_qbar_near_zero_is_accurate_to_its_conditioning():
    """Near the deadbeat torque Q̄ → 0 and relative accuracy is bounded by κ ε: within a few ulps."""
    cond = conditioning_near_deadbeat()
    assert cond["points"] > 50
    assert cond["worst_error_over_kappa_eps"] <= cond["ulps_allowed"], cond
