"""
CasADi ``nlpsol`` on the shipped Functions
==========================================

The package ships the derivation's Functions serialised for CasADi, with a manifest naming each
one's inputs and outputs. This script loads Eq. (47) and the smooth validity margins of the
linearised gait, and asks IPOPT for the deadbeat torque at T_set = 0.9 s with every margin kept
≥ 0.01, as `rimless.design` does. (For the nonlinear margins, ``no_fixed_point`` is a Newton
residual test, not a distance from an edge: `rimless.design.CHECK_ONLY_MARGINS` leaves it out.)
"""
import json

import casadi as ca

import rimless
import rimless.params
from rimless import _library, analytic

folder = _library.casadi_dir()                     # rimless/_data/rimless_wheel/casadi in the installed package
manifest = json.loads((folder / "MANIFEST.json").read_text())
qbar = ca.Function.load(str(folder / "rimless_cg_qbar.casadi"))
margins = ca.Function.load(str(folder / "rimless_cg_margins_linear.casadi"))
print("inputs:", qbar.name_in(), "margins:", margins.name_out())

p = rimless.Params()                               # the paper's walker
walker = [getattr(p, name) for name in rimless.params.PARAMETER_NAMES]   # M, l, g, alpha, phi, d
u0, t_set = ca.MX.sym("u0"), 0.9
q = qbar(*walker, u0, t_set)[0]
g = ca.vertcat(*margins(*walker, u0, t_set))
solver = ca.nlpsol("deadbeat", "ipopt", {"x": u0, "f": q**2, "g": g},
                   {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-12})
result = solver(x0=-0.3, lbx=-1, ubx=1, lbg=0.01, ubg=ca.inf)
print("IPOPT:", solver.stats()["return_status"])
print(f"u0* = {float(result['x']):.10f} N·m")
print(f"closed form analytic.deadbeat_u0: {analytic.deadbeat_u0(t_set):.10f} N·m")
