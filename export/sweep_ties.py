"""Tied keys of a sweep file (``[tie]``): a design key computed from others, design by
design, by a small expression.

Allowed: numbers, design keys (``gear.flexspline_teeth``: the design's own value), ``+ - *
/``, unary minus and parentheses. Nothing else: no bare names, calls, powers, comparisons or
attributes of anything but a section. A division by zero gives NaN (the loader then refuses
that design); a count key takes a whole result as an int (any other result is left for the
loader to refuse).

Examples
--------
>>> tie = parse_tie("gear.circular_spline_teeth", "gear.flexspline_teeth + 2")
>>> tie.references, tie.value({"gear.flexspline_teeth": 160})
(('gear.flexspline_teeth',), 162)
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from typing import Any

from strainwave.profiles.keys import KEYS

__all__ = ["Tie", "TieError", "parse_tie"]

_OPERATORS = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b,
              ast.Mult: lambda a, b: a * b, ast.Div: lambda a, b: a / b}
_ALLOWED = "allowed are numbers, design keys, + - * /, unary minus and parentheses"


class TieError(ValueError):
    """An expression that is not of the allowed form; the message says which part."""


@dataclass(frozen=True)
class Tie:
    """The key ``key`` = ``expression`` (parsed into ``tree``)."""

    key: str
    expression: str
    tree: ast.Expression

    @property
    def references(self) -> tuple[str, ...]:
        """The design keys the expression uses, in order."""
        return tuple(f"{n.value.id}.{n.attr}" for n in ast.walk(self.tree.body)
                     if isinstance(n, ast.Attribute) and isinstance(n.value, ast.Name))

    def value(self, values: dict[str, Any]) -> Any:
        """The tied value from the design's ``values`` (dotted key -> value)."""
        try:
            result = _evaluate(self.tree.body, values)
        except ZeroDivisionError:
            return float("nan")
        kind = KEYS[self.key].kind
        if kind == "count" and isinstance(result, float) and result.is_integer():
            return int(result)
        return result


def _problem(node: ast.AST, sections: set[int]) -> str | None:
    if isinstance(node, ast.BinOp):
        return None if type(node.op) in _OPERATORS else f"the operator {type(node.op).__name__}"
    if isinstance(node, ast.UnaryOp):
        return None if isinstance(node.op, (ast.USub, ast.UAdd)) else "that unary operator"
    if isinstance(node, ast.Constant):
        number = isinstance(node.value, (int, float)) and not isinstance(node.value, bool)
        return None if number else f"the constant {node.value!r}"
    if isinstance(node, ast.Attribute):
        key = f"{node.value.id}.{node.attr}" if isinstance(node.value, ast.Name) else None
        return None if key in KEYS else f"{ast.unparse(node)!r} is not a design key"
    if isinstance(node, ast.Name):
        return None if id(node) in sections else \
            f"{node.id!r} is not a design key (design keys are SECTION.KEY)"
    if isinstance(node, (ast.operator, ast.unaryop, ast.expr_context)):
        return None
    return f"{ast.unparse(node)!r} is not allowed"


def parse_tie(key: str, expression: str) -> Tie:
    """The tie ``key = expression``; raises :class:`TieError` naming what is not allowed."""
    try:
        tree = ast.parse(expression, mode="eval")
    except SyntaxError:
        raise TieError("not an expression") from None
    sections = {id(n.value) for n in ast.walk(tree.body) if isinstance(n, ast.Attribute)}
    for node in ast.walk(tree.body):
        problem = _problem(node, sections)
        if problem:
            raise TieError(f"{problem}; {_ALLOWED}")
    return Tie(key=key, expression=expression, tree=tree)


def _evaluate(node: ast.AST, values: dict[str, Any]) -> Any:
    if isinstance(node, ast.BinOp):
        return _OPERATORS[type(node.op)](_evaluate(node.left, values),
                                         _evaluate(node.right, values))
    if isinstance(node, ast.UnaryOp):
        value = _evaluate(node.operand, values)
        return -value if isinstance(node.op, ast.USub) else value
    if isinstance(node, ast.Constant):
        return node.value
    return values[f"{node.value.id}.{node.attr}"]
