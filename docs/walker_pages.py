"""A docs page per walker, written from the walker's folder when the docs are built.

Every walker of `rimless.walkers()` gets `docs/walkers/<name>.rst`: its model (the derivation's
own account of it, `walkers/<name>/derivation/model.py`'s docstring), its parameter table (from
its manifest: unit, meaning, the range its sign allows, the default, and the parameter conditions
its derivation states), its variants, inputs and state, its gaits at the defaults with their
multipliers (computed now, by the walker's own simulator), the analyses it offers, its independent
reference (the files of verify/ that name it) and its literature. Nothing here names a walker: a
new folder of walkers/ gets its page without anyone writing one. docs/walkers/ is build output.

The page's figure draws the walker at its gait from the walker's own data: its geometry is
declared in `walkers/<name>/drawing.toml` (segments from the stance foot, as expressions of the
gait's state and the walker's parameters), the state is the gait computed for the page.
"""
from __future__ import annotations

import ast
import inspect
import json
import math
import operator
import tomllib
from collections.abc import Iterable
from pathlib import Path
from typing import Any, NamedTuple

ROOT = Path(__file__).resolve().parent.parent
# What a parameter's sign in the walker's table allows.
SIGN_RANGE = {"positive": "> 0", "nonnegative": "≥ 0", "real": "any real"}
# Each analysis a walker may offer, the attribute of `rimless.walker(name)` that gives it.
ANALYSES = {
    "analytic": "closed forms, evaluated by the generated C library",
    "hybrid": "the simulated walker: its gaits and every multiplier of its return map",
    "atlas": "maps over a grid of controls",
    "design": "a controller for a goal, confirmed by the simulator",
}
# A capability's meaning, as walker.toml's comments give it.
CAPABILITIES = {
    "closed_forms": "closed forms of Q̄ and the steady gait",
    "step_map": "the step map in closed form, its basin",
    "fast_route": "the one-state fast route in generated C",
    "contact_check": "the flight check of the stance leg's normal reaction",
    "deadbeat": "the deadbeat torque",
    "atlas": "the stability atlas over (u0, T_set)",
    "design": "the design tool",
    "hybrid_n": "the generic n-state hybrid simulator",
    "generated_route": "its gait and return-map Jacobian in the generated C library",
    "reduces_to_rimless_wheel": "the rimless wheel's closed forms through a derived map",
    "posture_full": "the full four-state walk under the posture constraint",
}


# What a drawing's expression may use (walkers/<name>/drawing.toml): numbers, names, these
# operators and these functions.
_OPERATORS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
              ast.Pow: operator.pow, ast.USub: operator.neg, ast.UAdd: operator.pos}
_FUNCTIONS = {"round": round, "sin": math.sin, "cos": math.cos}


def evaluate(expression: str, names: dict[str, float]) -> float:
    """The value of a drawing's arithmetic expression over `names` (and pi); ValueError names
    anything else it meets."""
    def value(node: ast.AST) -> float:
        if isinstance(node, ast.Expression):
            return value(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
            return float(node.value)
        if isinstance(node, ast.Name):
            if node.id == "pi":
                return math.pi
            if node.id not in names:
                raise ValueError(f"drawing expression {expression!r}: no value named {node.id!r} "
                                 f"(the gait's state, the parameters, [values]: {sorted(names)})")
            return float(names[node.id])
        if isinstance(node, ast.BinOp) and type(node.op) in _OPERATORS:
            return _OPERATORS[type(node.op)](value(node.left), value(node.right))
        if isinstance(node, ast.UnaryOp) and type(node.op) in _OPERATORS:
            return _OPERATORS[type(node.op)](value(node.operand))
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in _FUNCTIONS
                and not node.keywords):
            return float(_FUNCTIONS[node.func.id](*(value(a) for a in node.args)))
        raise ValueError(f"drawing expression {expression!r}: {ast.dump(node)} is not arithmetic")
    return value(ast.parse(expression, mode="eval"))


def _seeded(walker: Any, name: str) -> Any:
    """The walker's gait `name` at its defaults, by the protocol: its seed continued to the default
    slope, at the paper's control where the walker takes inputs (`Walker.nominal_inputs`)."""
    from rimless import atlas
    if not walker.inputs:
        return atlas.seeded_gait(walker, walker.Params(), name)
    return walker.gait(walker.Params(), name=name, **walker.nominal_inputs)


def drawing_state(walker: Any, config: dict[str, Any]) -> tuple[str, tuple[float, ...]]:
    """(which gait, its state) that the walker's figure shows: the first seeded gait at the
    defaults (walker.toml's [[gaits]]), else the gait at the paper's control; () if it has none."""
    try:
        fixed_point = walker.hybrid.fixed_point
    except (ValueError, AttributeError):
        return "no gait", ()
    if "u0" not in inspect.signature(fixed_point).parameters:
        seed = config.get("gaits", [{}])[0]
        if not seed:
            return "no gait", ()
        return f"its {seed['name']} gait", tuple(_seeded(walker, seed["name"]).state)
    control = tomllib.loads((ROOT / "params" / "paper.toml").read_text(encoding="utf-8"))["control"]
    gait = fixed_point(float(control["u0"]), float(control["t_set"]))
    return "its gait at the paper's control", tuple(getattr(gait, "state", None) or ())


def segments(drawing: dict[str, Any], names: dict[str, float]) -> list[tuple[str, tuple[float, float], tuple[float, float]]]:
    """The drawing's line segments (name, start, end), from the stance foot at the origin:
    each from a named point, along (sin angle, cos angle) times its length."""
    points = {"foot": (0.0, 0.0)}
    out = []
    for segment in drawing["segment"]:
        start = points.get(segment["from"])
        if start is None:
            raise ValueError(f"drawing segment {segment['name']!r} starts at {segment['from']!r}, "
                             f"not a point drawn before it ({sorted(points)})")
        count = int(evaluate(segment["repeat"], names)) if "repeat" in segment else 1
        for k in range(count):
            scope = {**names, "k": float(k)}
            angle, length = evaluate(segment["angle"], scope), evaluate(segment["length"], scope)
            end = (start[0] + length * math.sin(angle), start[1] + length * math.cos(angle))
            out.append((segment["name"], start, end))
            points.setdefault(segment["to"], end)
    return out


class Figure(NamedTuple):
    """What a walker's figure shows: the gait, the names and values of its state, the segments
    (name, start, end) from the stance foot at the origin, and the slope [rad]."""
    which: str
    state_names: tuple[str, ...]
    state: tuple[float, ...]
    values: dict[str, float]
    lines: list[tuple[str, tuple[float, float], tuple[float, float]]]
    slope: float


def figure_data(name: str) -> Figure | None:
    """The walker's figure from walkers/<name>/drawing.toml at its gait, or None when its folder
    declares no drawing."""
    import rimless

    path = ROOT / "walkers" / name / "drawing.toml"
    if not path.is_file():
        return None
    drawing = tomllib.loads(path.read_text(encoding="utf-8"))
    walker = rimless.walker(name)
    config = tomllib.loads((ROOT / "walkers" / name / "walker.toml").read_text(encoding="utf-8"))
    which, state = drawing_state(walker, config)
    state_names = tuple(drawing.get("state", walker.state))
    names = {n: float(getattr(walker.Params(), n)) for n in rimless._library.manifest(name)["parameters"]}
    names.update(zip(state_names, state))
    values = {}
    for key, expression in drawing.get("values", {}).items():
        names[key] = values[key] = evaluate(expression, names)
    return Figure(which, state_names[:len(state)], state, values, segments(drawing, names),
                  evaluate(drawing["slope"], names))


def draw(name: str, out: Path) -> str | None:
    """Draw walker `name` at its gait on its slope into `out` (PNG), from walkers/<name>/drawing.toml;
    returns the caption, or None when the folder declares no drawing."""
    import matplotlib
    import matplotlib.pyplot as plt

    import rimless

    matplotlib.use("Agg")
    data = figure_data(name)
    if data is None:
        return None
    xs = [x for _, a, b in data.lines for x in (a[0], b[0])]
    ys = [y for _, a, b in data.lines for y in (a[1], b[1])]
    span = max(max(xs) - min(xs), max(ys) - min(ys), 1e-9)
    left, right = min(xs) - 0.3 * span, max(xs) + 0.3 * span
    fig, ax = plt.subplots(figsize=(4.0, 3.0))
    ground = [-math.tan(data.slope) * x for x in (left, right)]
    ax.plot([left, right], ground, color="0.3", lw=1.5)
    ax.fill_between([left, right], ground, min(ground) - 0.15 * span, color="0.9")
    colours: dict[str, str] = {}
    for label, a, b in data.lines:
        first = label not in colours
        colour = colours.setdefault(label, f"C{len(colours)}")
        ax.plot([a[0], b[0]], [a[1], b[1]], color=colour, lw=2, solid_capstyle="round", label=label if first else None)
    ax.plot(0.0, 0.0, "o", color="k", ms=4)
    ax.set_aspect("equal")
    ax.set_xlim(left, right)
    ax.axis("off")
    ax.legend(loc="upper right", fontsize=7, frameon=False)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    shown = [f"{n} = {v:.4g}" for n, v in zip(data.state_names, data.state)]
    shown += [f"{n} = {v:.4g}" for n, v in data.values.items()]
    at = f"{data.which} ({', '.join(shown)})" if data.state else f"its table's defaults ({', '.join(shown)})"
    return (f"{rimless.walker(name).title} at {at}, on its slope of {data.slope:.4g} rad; "
            f"drawn from walkers/{name}/drawing.toml.")


def _table(header: Iterable[str], rows: Iterable[Iterable[str]]) -> str:
    lines = [".. list-table::", "   :header-rows: 1", ""]
    for row in [list(header), *map(list, rows)]:
        lines += [("   * - " if i == 0 else "     - ") + (cell or "—") for i, cell in enumerate(row)]
    return "\n".join(lines) + "\n\n"


def _literal(text: object) -> str:
    return f"``{text}``"


def _module_docstring(path: Path) -> str:
    if not path.is_file():
        return ""
    return ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""


def _number(x: complex | float) -> str:
    if isinstance(x, complex):
        if abs(x.imag) < 1e-12 * max(1.0, abs(x)):
            x = x.real
        else:
            return f"{x.real:.10g} {'+' if x.imag >= 0 else '−'} {abs(x.imag):.10g}j"
    return f"{x:.10g}"


def _gaits(walker: Any, config: dict[str, Any]) -> list[tuple[str, str, list[tuple[str, str]]]]:
    """(gait, how it was found, [(quantity, value)]) at the walker's defaults."""
    found = []
    try:
        fixed_point = walker.hybrid.fixed_point
    except (ValueError, AttributeError):   # a walker without a simulator has no gaits to show
        return found
    takes_controls = "u0" in inspect.signature(fixed_point).parameters
    if not takes_controls:
        for seed in config.get("gaits", []):
            gait = _seeded(walker, seed["name"])
            rows = [(f"state ``{n}``", _number(v)) for n, v in zip(walker.state, gait.state)]
            rows.append(("period", _number(gait.period)))
            rows += [(f"eigenvalue λ{k + 1}", _number(complex(e))) for k, e in enumerate(gait.eigenvalues)]
            rows.append(("stable (every \\|λ\\| < 1)", str(bool(gait.stable))))
            pushed = "".join(f", {k} = {v:g}" for k, v in walker.nominal_inputs.items())
            found.append((seed["name"], f"seeded by walker.toml's ``[[gaits]]`` at slope {seed['slope']:g}, "
                                        f"continued to the default slope{pushed}", rows))
        return found
    # A controlled walker: its gait at the paper's control (params/paper.toml's [control]), for
    # every variant its simulator takes.
    control = tomllib.loads((ROOT / "params" / "paper.toml").read_text(encoding="utf-8"))["control"]
    u0, t_set = float(control["u0"]), float(control["t_set"])
    takes_model = "model" in inspect.signature(fixed_point).parameters
    for variant in (walker.variants if takes_model else walker.variants[:1]):
        try:
            gait = fixed_point(u0, t_set, model=variant) if takes_model else fixed_point(u0, t_set)
        except Exception as exc:  # a variant without this route says so on the page
            found.append((variant, f"u0 = {u0:g} N·m, T_set = {t_set:g} s", [("no gait", type(exc).__name__)]))
            continue
        rows = []
        for field, label in (("thd_plus", "post-impact velocity θ̇⁺ [rad/s]"), ("period", "period [s]"),
                             ("qbar", "Q̄ (the stance phase's transition)"),
                             ("multiplier", "λ = Q̄R̄ (the return map's multiplier)")):
            if getattr(gait, field, None) is not None:
                rows.append((label, _number(float(getattr(gait, field)))))
        for k, e in enumerate(getattr(gait, "eigenvalues", None) or ()):
            rows.append((f"eigenvalue λ{k + 1}", _number(complex(e))))
        label = variant if takes_model else "its simulator's default model"
        found.append((label, f"u0 = {u0:g} N·m, T_set = {t_set:g} s (the paper's control)", rows))
    return found


def _inputs(walker: Any) -> str:
    """The arguments the walker's gait takes before its parameters, with their units."""
    try:
        signature = inspect.signature(walker.hybrid.fixed_point)
    except (ValueError, AttributeError):
        return "none (no simulator)"
    names = []
    for name in signature.parameters:
        if name == "params":
            break
        names.append(name)
    units = {"u0": "u0 [N·m]", "t_set": "T_set [s]", "guess": "a guess of the post-heelstrike state"}
    return ", ".join(f"``{n}`` ({units[n]})" if n in units else f"``{n}``" for n in names) or "none"


def _offered(walker: Any, attr: str) -> tuple[str]:
    """Whether the walker offers an analysis, or the walker's own reason why not."""
    try:
        return ("yes" if getattr(walker, attr) is not None else "no",)
    except ValueError as exc:
        return (f"no: {exc}",)


def _references(name: str) -> list[tuple[str, str]]:
    """verify/'s files that name the walker, with the first line of their docstring."""
    out = []
    for path in sorted((ROOT / "verify").glob("*.py")):
        text = path.read_text(encoding="utf-8")
        if name in text and path.stem not in ("__init__", "__main__"):
            out.append((f"verify/{path.name}", _module_docstring(path).split("\n\n")[0].replace("\n", " ")))
    return out


def page(name: str, figure: Path | None = None) -> str:
    """The reStructuredText page of walker `name`; with `figure` (a PNG path beside the page), its
    drawing there too."""
    import rimless
    walker = rimless.walker(name)
    folder = ROOT / "walkers" / name
    config = tomllib.loads((folder / "walker.toml").read_text(encoding="utf-8"))
    manifest = rimless._library.manifest(name)
    title = f"{name}: {walker.title}"
    out = [f".. _walker-{name}:\n\n{title}\n{'=' * len(title)}\n\n"]
    out.append(f"*{walker.source}*\n\n``rimless.walker(\"{name}\")``; its folder is ``walkers/{name}/``, "
               f"its C prefix ``{walker.c_prefix}``.\n\n")
    caption = draw(name, figure) if figure is not None else None
    if caption:
        escaped = caption.replace("_", "\\_")
        out.append(f".. figure:: {figure.name}\n   :width: 60%\n\n   {escaped}\n\n")
    elif figure is not None:
        out.append(f"No figure: the folder has no ``drawing.toml`` (``walkers/{name}/drawing.toml`` declares how "
                   "the docs draw a walker; see the other walkers' for the form).\n\n")
    model = _module_docstring(folder / "derivation" / "model.py")
    if model:
        out.append("The model\n---------\n\n" + "\n\n".join(
            " ".join(line.strip() for line in p.splitlines()).replace("*", "\\*").replace("|", "\\|")
            .replace("_", "\\_").replace("`", "\\`")
            for p in model.split("\n\n")) + "\n\n")
    defaults = walker.Params()
    out.append("Parameters\n----------\n\n")
    out.append(_table(("name", "unit", "meaning", "range", "default"), (
        (_literal(row["name"]), row["unit"], row["meaning"], SIGN_RANGE.get(row["sign"], row["sign"]),
         _number(float(getattr(defaults, row["name"])))) for row in manifest["parameter_table"])))
    documented = manifest["walker"].get("documented_range", {})
    if documented:   # walker.toml [documented_range]: where the global search finds every gait (issue #27)
        units = {row["name"]: row["unit"] for row in manifest["parameter_table"]}
        out.append("The global search (``w.gaits()``, no guess) is documented to find every period-one gait "
                   "over: " + ", ".join(f"{_literal(k)} from {_number(lo)} to {_number(hi)} {units.get(k, '')}".rstrip()
                                        for k, (lo, hi) in documented.items())
                   + " (walker.toml ``[documented_range]``; its comment says where an end is excluded).\n\n")
    derived = ROOT / "generated" / name / "derived.json"
    conditions = [c for c in json.loads(derived.read_text(encoding="utf-8")).get("conditions", [])
                  if c.get("scope") == "parameters"] if derived.is_file() else []
    if conditions:
        out.append("The parameter conditions its derivation states, each a ``GaitError`` reason:\n\n"
                   + "".join(f"- ``{c['name'].upper()}``: {c['message']}\n" for c in conditions) + "\n")
    for alias in walker.aliases or ():
        out.append(f"Alias: ``{alias.get('name')}`` ({alias.get('meaning', '')}).\n\n")
    out.append("Variants, inputs and state\n--------------------------\n\n")
    out.append(f"- variants (the default first): {', '.join(_literal(v) for v in walker.variants)}\n")
    out.append(f"- inputs of its gait (``.hybrid.fixed_point``, besides the parameters): {_inputs(walker)}\n")
    out.append(f"- state: {', '.join(_literal(s) for s in walker.state)}\n\n")
    out.append("Gaits at the defaults\n---------------------\n\n"
               "Computed when this page was built, by the walker's simulator at its table's defaults. "
               "λ are the return map's multipliers; the gait is stable where every \\|λ\\| < 1.\n\n")
    for gait_name, how, rows in _gaits(walker, config):
        out.append(f"**{gait_name}** ({how}):\n\n" + _table(("quantity", "value"), rows))
    out.append("Analyses\n--------\n\n")
    out.append(_table(("analysis", "what it gives", "offered"), (
        (f"``.{attr}``", text, *_offered(walker, attr)) for attr, text in ANALYSES.items())))
    out.append(_table(("capability (walker.toml)", "meaning", "value"), (
        (_literal(k), CAPABILITIES.get(k, ""), str(v).lower()) for k, v in walker.capabilities.items())))
    out.append("Independent reference and literature\n------------------------------------\n\n")
    references = _references(name)
    out.append("".join(f"- ``{path}``: {text}\n" for path, text in references) if references
               else "- none in verify/ yet\n")
    out.append(f"- {walker.source}\n")
    return "".join(out)


def write_walker_pages(out_dir: Path) -> list[Path]:
    """Write every walker's page and an index of them into `out_dir`; returns the pages."""
    import rimless
    out_dir.mkdir(parents=True, exist_ok=True)
    pages = []
    for name in rimless.walkers():
        path = out_dir / f"{name}.rst"
        text = page(name, out_dir / f"{name}.png")
        if not path.is_file() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8")
        pages.append(path)
    index = ("The walkers\n===========\n\nOne page per walker of ``rimless.walkers()``, written from its folder "
             "when the docs are built. :doc:`../walkers` tells how to add one.\n\n.. toctree::\n   :maxdepth: 1\n\n"
             + "".join(f"   {p.stem}\n" for p in pages))
    (out_dir / "index.rst").write_text(index, encoding="utf-8")
    return pages
