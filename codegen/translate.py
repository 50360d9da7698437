"""Translate a SymPy srepr string into a CasADi SX expression by walking its syntax tree.

The srepr is parsed with `ast` (never evaluated) and each node is mapped to the CasADi operation
of the same meaning. Only the node types the derivation produces are accepted; anything else is
an error naming the node, so a new kind of expression cannot slip through untranslated.
"""
from __future__ import annotations

import ast
import math
from collections.abc import Mapping
from fractions import Fraction

import casadi as ca

_UNARY = {
    "sin": ca.sin, "cos": ca.cos, "tan": ca.tan, "sinh": ca.sinh, "cosh": ca.cosh,
    "tanh": ca.tanh, "exp": ca.exp, "log": ca.log, "Abs": ca.fabs, "sign": ca.sign,
    "atan": ca.atan, "asin": ca.asin, "acos": ca.acos,
    "cot": lambda x: 1 / ca.tan(x), "sqrt": ca.sqrt,
}
_RELATIONS = {
    "StrictGreaterThan": lambda a, b: a > b, "GreaterThan": lambda a, b: a >= b,
    "StrictLessThan": lambda a, b: a < b, "LessThan": lambda a, b: a <= b,
}


class TranslationError(ValueError):
    pass


class Hoister:
    """Collects the parameter-only subexpressions of a translation as symbols k_0, k_1, ...

    A batch call evaluates them once (Function `pre`) instead of once per point: cos α, √(g/l),
    the bounds of (12) and every product of them. Equal subtrees share one symbol.
    """

    def __init__(self, parameters: set[str]):
        self.parameters = parameters
        self.symbols: list[ca.SX] = []
        self.values: list[ca.SX] = []
        self._by_key: dict[str, ca.SX] = {}
        # id(node) -> (node, names). The node is kept so that its id cannot be reused by a node
        # of a later tree while the entry exists.
        self._names: dict[int, tuple[ast.AST, frozenset[str]]] = {}

    def names(self, node: ast.AST) -> frozenset[str]:
        entry = self._names.get(id(node))
        if entry is None or entry[0] is not node:
            found = set()
            for sub in ast.walk(node):
                if isinstance(sub, ast.Call) and isinstance(sub.func, ast.Name) and sub.func.id == "Symbol":
                    found.add(_const(sub.args[0]))
            entry = self._names[id(node)] = (node, frozenset(found))
        return entry[1]

    def hoistable(self, node: ast.AST) -> bool:
        names = self.names(node)
        return bool(names) and names <= self.parameters

    def symbol(self, key: str, value: ca.SX) -> ca.SX:
        if key not in self._by_key:
            k = ca.SX.sym(f"k_{len(self.symbols)}")
            self.symbols.append(k)
            self.values.append(value)
            self._by_key[key] = k
        return self._by_key[key]


def _const(node: ast.AST):
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        return -_const(node.operand)
    if not isinstance(node, ast.Constant):
        raise TranslationError(f"expected a constant, got {ast.dump(node)}")
    return node.value


def _is_number(node: ast.AST) -> bool:
    return isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in (
        "Integer", "Rational", "Float")


def _power(base: ca.SX, exponent: ast.AST, env) -> ca.SX:
    """b**e, with the common exponents mapped to cheaper and exactly rounded operations."""
    if isinstance(exponent, ast.Call) and exponent.func.id in ("Integer", "Rational"):
        value = Fraction(*(int(_const(a)) for a in exponent.args))
        if value == Fraction(1, 2):
            return ca.sqrt(base)
        if value == Fraction(-1, 2):
            return 1 / ca.sqrt(base)
        if value.denominator == 1:
            n = value.numerator
            if n == -1:
                return 1 / base
            if n == 2:
                return ca.constpow(base, 2)
            if n == -2:
                return 1 / ca.constpow(base, 2)
            return ca.constpow(base, n)
    return ca.power(base, _walk(exponent, env))


def _walk(node: ast.AST, env: Mapping[str, ca.SX], hoist: Hoister | None = None):
    if hoist is not None and hoist.hoistable(node):
        return hoist.symbol(ast.dump(node), _walk(node, env, None))
    if isinstance(node, ast.Name):
        if node.id == "pi":
            return ca.SX(math.pi)
        if node.id == "E":
            return ca.SX(math.e)
        if node.id in ("true", "false"):
            return ca.SX(1.0 if node.id == "true" else 0.0)
        raise TranslationError(f"unknown name {node.id}")
    if not isinstance(node, ast.Call) or not isinstance(node.func, ast.Name):
        raise TranslationError(f"unsupported node {ast.dump(node)[:80]}")
    head, args = node.func.id, node.args
    if head == "Symbol":
        name = _const(args[0])
        if name not in env:
            raise TranslationError(f"symbol {name} has no binding")
        return env[name]
    if head == "Integer":
        return ca.SX(float(int(_const(args[0]))))
    if head == "Rational":
        p, q = (int(_const(a)) for a in args)
        return ca.SX(p / q)
    if head == "Float":
        return ca.SX(float(_const(args[0])))
    if head in ("Add", "Mul"):
        combine = (lambda a, b: a + b) if head == "Add" else (lambda a, b: a * b)
        terms = list(args)
        if hoist is not None:
            # The parameter-only and constant terms of a sum or product become one coefficient,
            # hoisted when it involves a parameter, and applied last: k1·sh·ch and 2·k2·sh·ch then
            # share sh·ch under CSE instead of computing (k1·sh)·ch and ((2·k2)·sh)·ch.
            fixed = [a for a in terms if hoist.hoistable(a) or _is_number(a)]
            if fixed and len(fixed) < len(terms):
                value = _walk(fixed[0], env)
                for a in fixed[1:]:
                    value = combine(value, _walk(a, env))
                if any(hoist.hoistable(a) for a in fixed):
                    value = hoist.symbol(head + ":" + "|".join(ast.dump(a) for a in fixed), value)
                terms = [a for a in terms if a not in fixed]
                out = _walk(terms[0], env, hoist)
                for a in terms[1:]:
                    out = combine(out, _walk(a, env, hoist))
                return combine(out, value)
        out = _walk(terms[0], env, hoist)
        for a in terms[1:]:
            out = combine(out, _walk(a, env, hoist))
        return out
    if head == "Pow":
        return _power(_walk(args[0], env, hoist), args[1], env)
    if head in _UNARY:
        (a,) = args
        return _UNARY[head](_walk(a, env, hoist))
    if head in ("Max", "Min"):
        fold = ca.fmax if head == "Max" else ca.fmin
        out = _walk(args[0], env, hoist)
        for a in args[1:]:
            out = fold(out, _walk(a, env, hoist))
        return out
    if head in _RELATIONS:
        return _RELATIONS[head](_walk(args[0], env, hoist), _walk(args[1], env, hoist))
    if head == "Piecewise":
        # Piecewise((e1, c1), (e2, c2), ..., (en, True)) → nested if_else from the last piece.
        pieces = [(p.args[0], p.args[1]) for p in args]
        out = None
        for expr, cond in reversed(pieces):
            value = _walk(expr, env, hoist)
            is_true = isinstance(cond, ast.Name) and cond.id == "true"
            if out is None:
                if not is_true:
                    raise TranslationError("Piecewise without a final True piece")
                out = value
            else:
                out = ca.if_else(_walk(cond, env, hoist), value, out)
        return out
    raise TranslationError(f"no CasADi translation for {head}")


def translate(srepr: str, env: Mapping[str, ca.SX], hoist: Hoister | None = None) -> ca.SX:
    """The CasADi SX expression of a SymPy srepr, with symbols looked up by name in `env`.

    With a Hoister, parameter-only subexpressions become its symbols (see Hoister).
    """
    tree = ast.parse(srepr, mode="eval")
    return _walk(tree.body, env, hoist)
