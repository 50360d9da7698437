"""Garcia, Chatterjee, Ruina & Coleman (1998), the simplest walker's equations as printed.

This is the one file of the walker where a published formula may appear. Nothing derives from
it: outputs.comparisons() and tests/test_two_legged_derivation.py compare the derivation
(model.py, the limit beta -> 0 of the finite-foot-mass walker's Lagrangian and momentum balance)
with these printed forms, and a disagreement would be an erratum. Do not correct anything here.

The printed reset holds at heelstrike, phi = 2 theta; the derived one holds at any state, so the
two are compared on the guard.
"""
from __future__ import annotations

import sympy as sp

from walkers.simplest_walker.derivation.symbols import gamma, phi, phid, thd, theta

# The equations of motion in the limit: theta'' = sin(theta - gamma),
# phi'' = sin(theta - gamma) + (theta'^2 - cos(theta - gamma)) sin(phi), as the first-order flow.
_thdd = sp.sin(theta - gamma)
_phidd = sp.sin(theta - gamma) + (thd**2 - sp.cos(theta - gamma)) * sp.sin(phi)

# label -> printed right-hand side (a column Matrix), keyed by Result.paper_key.
PRINTED: dict[str, sp.Matrix] = {
    "flow": sp.Matrix([thd, _thdd, phid, _phidd]),
    # Heelstrike: theta+ = -theta-, theta'+ = cos(2 theta) theta'-, phi+ = -2 theta-,
    # phi'+ = cos(2 theta)(1 - cos(2 theta)) theta'-.
    "reset": sp.Matrix([-theta, sp.cos(2 * theta) * thd, -2 * theta,
                        sp.cos(2 * theta) * (1 - sp.cos(2 * theta)) * thd]),
}
# The state at which the printed reset holds: heelstrike, phi = 2 theta.
PRINTED_ON = {"reset": {phi: 2 * theta}}
