"""What every generated C file shares, whichever walker and route writes it: the status codes the
C wrappers add after the derived conditions', and CasADi's code generator writing a library's
hidden C (codegen.generate and codegen.two_legged_route both read it)."""
from __future__ import annotations

import tempfile
from pathlib import Path

import casadi as ca

# Status codes after the derived conditions: input validation done by the C wrapper itself.
WRAPPER_STATUSES = (
    ("NONFINITE_INPUT", "an input or parameter is NaN or infinite"),
    ("NONFINITE_RESULT", "the result overflowed to a non-finite value"),
    ("NULL_POINTER", "a pointer argument is NULL"),
    ("OVERLAPPING_BUFFERS", "an output buffer of a batch call overlaps an input or the other output"),
    # The hybrid walker's generated route (rimless_hybrid.h) also reports NO_FIXED_POINT and
    # FLIGHT, conditions the derivation names (walkers/rimless_wheel/derivation/nonlinear.py); and this one of its own:
    ("STEP_TOO_LONG", "the step is longer than the generated route resolves (omega T above its bound)"),
    ("UNKNOWN_MODEL", "model is not one of the walker's models (its _model enum)"),
    # Failures only rimless.hybrid (Python, CVODES) meets; listed here so that one vocabulary,
    # this enum, names every reason.
    ("INTEGRATOR_FAILED", "the CVODES integration or a Newton iteration of CasADi failed"),
    ("INITIAL_ERROR_UNRESOLVED", "the initial error d0 of Eq. (51) is below what the integrator resolves"),
    ("ROOT_UNRESOLVED", "the computed torque does not make Qbar vanish to rounding: not resolvable in double precision"),
    # Appended last, so that the codes before it keep their values.
    ("BATCH_TOO_LARGE", "a batch's n times its per-point output size exceeds the largest object (PTRDIFF_MAX bytes)"),
)

WRAPPER_CODE_BASE = 100  # the wrapper's codes follow the derived conditions' (1, 2, ...)


def status_table(conditions, wrapper_names, messages) -> list[dict]:
    """A generated C file's statuses: its own conditions (name, code, message), then the wrapper's
    codes of `wrapper_names` (WRAPPER_STATUSES' codes, each message from `messages` where the file
    words it its own way), as the manifest records them."""
    statuses = [{"name": name, "code": code, "message": message} for name, code, message in conditions]
    for name in wrapper_names:
        index = next(i for i, (n, _) in enumerate(WRAPPER_STATUSES) if n == name)
        statuses.append({"name": name, "code": WRAPPER_CODE_BASE + index,
                         "message": messages.get(name, WRAPPER_STATUSES[index][1])})
    return statuses


def _null_guarded(text: str, functions: list[ca.Function], null_status: str) -> str:
    """CasADi's entry point of each function, with a check of its pointer arguments first."""
    for f in functions:
        entry = (f"CASADI_SYMBOL_EXPORT int {f.name()}(const casadi_real** arg, casadi_real** res, casadi_int* iw, "
                 "casadi_real* w, int mem){\n")
        if text.count(entry) != 1:
            raise RuntimeError(f"CasADi's entry point of {f.name()} is not where codegen expects it")
        needed = ["arg == 0", "res == 0"] + (["iw == 0"] if f.sz_iw() > 0 else []) + (["w == 0"] if f.sz_w() > 0 else [])
        text = text.replace(entry, entry + f"  if ({' || '.join(needed)}) return {null_status};\n")
    return text


def casadi_c(stem: str, functions: list[ca.Function], c_dir: Path, header: str, public_header: str | None = None,
             null_status: str | None = None) -> None:
    """CasADi's C code for `functions` → c_dir/{stem}.c and .h, with the header line prepended.

    Every symbol of these files is hidden: the library exports only what the public headers
    declare (RIMLESS_API). `public_header`, if given, is included first: the entry points it
    declares keep the visibility of that declaration (casadi.external loads them). With
    `null_status` (a status the public header defines), each function's entry point returns it
    where arg, res, or a work array the function needs is NULL (CasADi's convention: a non-zero
    return is a failure), instead of dereferencing it."""
    with tempfile.TemporaryDirectory() as scratch:
        cg = ca.CodeGenerator(f"{stem}.c", {"with_header": True, "prefix": f"{stem}_"})
        for f in functions:
            cg.add(f)
        cg.generate(scratch + "/")
        for name in (f"{stem}.c", f"{stem}.h"):
            text = (Path(scratch) / name).read_text()
            if name.endswith(".c"):
                # CasADi's calling convention passes iw, w and mem to every function whether it
                # uses them or not. Only that warning is silenced, and only in these files.
                # Every symbol is hidden (<math.h> comes first, so that libm's functions keep
                # their visibility), CasADi's runtime helpers (casadi_sq, ...), which then inline
                # rather than go through the PLT, and the generated Functions alike
                # (CASADI_SYMBOL_EXPORT empty): the library exports only the API its public
                # headers declare. The entry points casadi.external loads are declared there,
                # with RIMLESS_API, and that earlier declaration gives their definitions here
                # its default visibility.
                if null_status is not None:
                    text = _null_guarded(text, functions, null_status)
                public = f'#include "{public_header}"\n' if public_header else ""
                text = ("#if defined(__GNUC__)\n#pragma GCC diagnostic ignored \"-Wunused-parameter\"\n#endif\n"
                        f"#include <math.h>\n{public}"
                        "#if defined(__GNUC__)\n#pragma GCC visibility push(hidden)\n#endif\n"
                        "#define CASADI_SYMBOL_EXPORT\n" + text)
            (c_dir / name).write_text(f"/* {header} */\n{text}")
