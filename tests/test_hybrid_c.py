"""The fast route's C API (rimless_hybrid.h) from C: tests/c/hybrid_driver.c under the strict
flags, plain (-O3), under ASan/UBSan and under ThreadSanitizer (conftest's c_build flavours)."""
from __future__ import annotations

import subprocess

import pytest


def _run(root, tmp_path, c_build, flavour: str) -> dict[str, str]:
    exe = c_build(flavour).link(root / "tests" / "c" / "hybrid_driver.c", tmp_path / "hybrid_driver")
    proc = subprocess.run([str(exe)], capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "runtime error" not in proc.stderr and "Sanitizer" not in proc.stderr, proc.stderr
    return {"stdout": proc.stdout}


def _value(stdout: str, label: str) -> str:
    line = next(line for line in stdout.splitlines() if line.startswith(label))
    return line[len(label):].split()[0]


@pytest.mark.parametrize("flavour", ["strict", "asan-ubsan", "tsan"])
def test_hybrid_driver(root, tmp_path, c_build, flavour):
    out = _run(root, tmp_path, c_build, flavour)["stdout"]
    # The linearised model's fast route against the closed forms (47), T* and (41) of rimless.h:
    # a Taylor flow and a quadrature against formulas, two independent routes.
    assert _value(out, "linear status") == "0" and _value(out, "nonlinear status") == "0"
    assert abs(float(_value(out, "linear multiplier - qbar"))) <= 1e-12
    assert abs(float(_value(out, "linear period - T*"))) <= 1e-12
    assert abs(float(_value(out, "linear thd_minus - steady_velocity"))) <= 1e-12
    assert _value(out, "far guess status") == "0"
    assert abs(float(out.split("thd_plus difference")[1].split()[0])) <= 1e-12
    assert _value(out, "scalar-batch mismatches") == "0"
    # The gait there by the independent reference of tests/gait_reference.py (SciPy DOP853 at rtol
    # 1e-13 with the variational equation, the energy integral, brentq; the driver's walker is the
    # paper's). Measured: the C route within 3e-15 (θ̇⁺) and 8e-15 (Q̄, the gait's "multiplier"
    # field) of it, where CVODES's Q̄ on this long step (omega (t_set + tau) = 6.9) is off by 3.6e-10.
    import gait_reference

    import rimless
    thd_plus, qbar = gait_reference.gait(-2.5042968, 0.07366003408779061, rimless.Params())
    window = out.split("narrow window status")[1].split()
    assert window[0] == "0"
    assert abs(float(window[2]) - thd_plus) <= 1e-12
    assert abs(float(window[4]) - qbar) <= 1e-12
    assert "nan input 1 step too long 1" in out
    assert "null 1 overlap 1 unknown model 1" in out
    assert "threads 3 threaded batch matches serial: 1" in out
    failed, total = (int(x) for x in out.split("big batch failed")[1].split(" of "))
    assert 0 < failed < total  # the batch spans gaits and failures


def test_torque_phase_code_grows_with_the_log_of_the_piece_count(root):
    """codegen/hybrid.py's chains of Taylor pieces: the C of the 32-piece chain with its Jacobian
    (what Newton and the multiplier take) is a few hundred lines more than the 4-piece one's, where
    an unrolled graph would hold eight times the pieces; and the route is one generated function
    per model."""
    import json

    import casadi as ca

    from codegen import generate, hybrid
    _, wiring = generate.load_walker("rimless_wheel")
    derived = generate.Derived(json.loads((root / "generated" / "rimless_wheel" / "derived.json").read_text()),
                               "rimless_cg_")
    dynamics = {f.name(): f for f in (generate.build_dynamics(derived, n, s) for n, s in wiring.DYNAMICS)}
    chains = hybrid.torque_chains(hybrid.taylor_piece(dynamics["stance_acceleration_nonlinear"]))
    assert [2 ** k for k in range(len(chains))] == list(hybrid.PIECE_COUNTS) and hybrid.PIECE_COUNTS[-1] == 32

    def lines(chain: ca.Function) -> int:
        s, q, h = ca.MX.sym("s", 2), ca.MX.sym("q", chain.size1_in(1)), ca.MX.sym("h")
        f = ca.Function("f", [s, q, h], [chain(s, q, h), ca.jacobian(chain(s, q, h), s)])
        generator = ca.CodeGenerator("f")
        generator.add(f)
        return len(generator.dump().splitlines())

    four, thirty_two = lines(chains[2]), lines(chains[5])
    assert thirty_two - four < 0.25 * four
    manifest = json.loads((root / "generated" / "rimless_wheel" / "c" / "manifest.json").read_text())["hybrid"]
    assert all(len(manifest["functions"][m]) == 1 for m in manifest["models"])
