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
    "cot": lambda x: 1 / ca.tan(x), "sqrt": ca.sqrt,
}
_RELATIONS = {
    "StrictGreaterThan": lambda a, b: a > b, "GreaterThan": lambda a, b: a >= b,
    "StrictLessThan": lambda a, b: a < b, "LessThan": lambda a, b: a <= b,
}


class TranslationError(ValueError):
    pass


def _const(node: ast.AST):
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        return -_const(node.operand)
    if not isinstance(node, ast.Constant):
        raise TranslationError(f"expected a constant, got {ast.dump(node)}")
    return node.value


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


def _walk(node: ast.AST, env: Mapping[str, ca.SX]):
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
    if head == "Add":
        out = _walk(args[0], env)
        for a in args[1:]:
            out = out + _walk(a, env)
        return out
    if head == "Mul":
        out = _walk(args[0], env)
        for a in args[1:]:
            out = out * _walk(a, env)
        return out
    if head == "Pow":
        return _power(_walk(args[0], env), args[1], env)
    if head in _UNARY:
        (a,) = args
        return _UNARY[head](_walk(a, env))
    if head in ("Max", "Min"):
        fold = ca.fmax if head == "Max" else ca.fmin
        out = _walk(args[0], env)
        for a in args[1:]:
            out = fold(out, _walk(a, env))
        return out
    if head in _RELATIONS:
        return _RELATIONS[head](_walk(args[0], env), _walk(args[1], env))
    if head == "Piecewise":
        # Piecewise((e1, c1), (e2, c2), ..., (en, True)) → nested if_else from the last piece.
        pieces = [(p.args[0], p.args[1]) for p in args]
        out = None
        for expr, cond in reversed(pieces):
            value = _walk(expr, env)
            is_true = isinstance(cond, ast.Name) and cond.id == "true"
            if out is None:
                if not is_true:
                    raise TranslationError("Piecewise without a final True piece")
                out = value
            else:
                out = ca.if_else(_walk(cond, env), value, out)
        return out
    raise TranslationError(f"no CasADi translation for {head}")


def translate(srepr: str, env: Mapping[str, ca.SX]) -> ca.SX:
    """The CasADi SX expression of a SymPy srepr, with symbols looked up by name in `env`."""
    tree = ast.parse(srepr, mode="eval")
    return _walk(tree.body, env)
