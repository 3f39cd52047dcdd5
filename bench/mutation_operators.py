"""The mutation operators of the ssmcheck campaign (cosmic-ray operator plugins).

cosmic-ray's core operators replace one operator token or number by another. The bugs that
matter most in a verifier are often of another shape: a forgotten ``abs``, one side of a
``max`` dropped (the lower joint limit), a term of a ``|`` dropped (``alpha`` ignored), the
wrong one of two sibling names (``c.ca`` / ``c.cb``), a slice one element short (a sample lost
at a block boundary). cosmic-ray has no operator for these, so they are written here as
cosmic-ray ``Operator`` subclasses and registered as the provider ``ssmcheck`` (in-process:
:func:`register` adds them to ``cosmic_ray.plugins.OPERATOR_PROVIDERS``).

Every operator rewrites one parso node by re-parsing a text replacement, so the mutated file is
real Python that cosmic-ray writes to disk and restores after the test run.
"""

from __future__ import annotations

import cosmic_ray.plugins
import parso
from cosmic_ray.operators.operator import Example, Operator

__all__ = ["OPERATORS", "CORE", "register"]

# Core cosmic-ray operators used: the realistic neighbour of each token (not every permutation:
# ``a + b -> a << b`` is a mutant no one writes and every test kills).
CORE = (
    "ReplaceBinaryOperator_Add_Sub",
    "ReplaceBinaryOperator_Sub_Add",
    "ReplaceBinaryOperator_Mul_Div",
    "ReplaceBinaryOperator_Div_Mul",
    "ReplaceBinaryOperator_Pow_Mul",
    "ReplaceBinaryOperator_BitOr_BitAnd",
    "ReplaceBinaryOperator_BitAnd_BitOr",
    "ReplaceComparisonOperator_Lt_LtE",
    "ReplaceComparisonOperator_LtE_Lt",
    "ReplaceComparisonOperator_Gt_GtE",
    "ReplaceComparisonOperator_GtE_Gt",
    "ReplaceComparisonOperator_Lt_Gt",
    "ReplaceComparisonOperator_Gt_Lt",
    "ReplaceComparisonOperator_LtE_GtE",
    "ReplaceComparisonOperator_GtE_LtE",
    "ReplaceComparisonOperator_Eq_NotEq",
    "ReplaceComparisonOperator_NotEq_Eq",
    "ReplaceComparisonOperator_Is_IsNot",
    "ReplaceComparisonOperator_IsNot_Is",
    "ReplaceUnaryOperator_Delete_USub",
    "ReplaceUnaryOperator_Delete_Invert",
    "ReplaceUnaryOperator_Delete_Not",
    "ReplaceAndWithOr",
    "ReplaceOrWithAnd",
    "ReplaceTrueWithFalse",
    "ReplaceFalseWithTrue",
    "AddNot",
    "NumberReplacer",
    "ZeroIterationForLoop",
    "ReplaceBreakWithContinue",
    "ReplaceContinueWithBreak",
)

_SWAP_CALL = {
    "maximum": "minimum",
    "minimum": "maximum",
    "max": "min",
    "min": "max",
    "argmin": "argmax",
    "argmax": "argmin",
    "nanmin": "nanmax",
    "nanmax": "nanmin",
    "all": "any",
    "any": "all",
}
_UNWRAP = {"abs", "sqrt", "clip", "maximum", "minimum", "max", "min"}  # f(x, ...) -> x
_SIBLINGS = {
    "ca": "cb",
    "cb": "ca",
    "p0": "p1",
    "p1": "p0",
    "v0": "v1",
    "v1": "v0",
    "q_min": "q_max",
    "q_max": "q_min",
    "xa": "xb",
    "xb": "xa",
    "va": "vb",
    "vb": "va",
    "ta": "tb",
    "tb": "ta",
    "has_a": "has_b",
    "has_b": "has_a",
    "lo": "hi",
    "hi": "lo",
    "human_p0": "human_p1",
    "human_p1": "human_p0",
    "human_v0": "human_v1",
    "human_v1": "human_v0",
    "a0": "a1",
    "a1": "a0",
    "b0": "b1",
    "b1": "b0",
}


def _replace(node, code: str):
    """A node parsed from ``code`` that takes ``node``'s place (keeping its leading space)."""
    prefix = node.get_first_leaf().prefix
    new = parso.parse(code).children[0]
    new.get_first_leaf().prefix = prefix
    return new


def _call(node):
    """``(callee name, argument nodes)`` when ``node`` is ``name(...)`` or ``x.name(...)``."""
    if node.type not in ("power", "atom_expr") or len(node.children) < 2:
        return None
    trailer = node.children[-1]
    if trailer.type != "trailer" or trailer.children[0].value != "(":
        return None
    callee = node.children[-2]
    if callee.type == "trailer" and callee.children[0].value == ".":
        name = callee.children[1].value
    elif callee.type == "name" and len(node.children) == 2:
        name = callee.value
    else:
        return None
    inner = trailer.children[1] if len(trailer.children) == 3 else None
    if inner is None:
        return name, []
    args = [inner]
    if inner.type == "arglist":
        args = [c for c in inner.children if c.type != "operator"]
    if any(a.type == "argument" for a in args):  # keyword or starred argument: leave alone
        return None
    return name, args


class SwapCall(Operator):
    """``np.maximum(...) -> np.minimum(...)``, ``min <-> max``, ``all <-> any``, argmin/argmax."""

    def mutation_positions(self, node):
        found = _call(node)
        if found and found[0] in _SWAP_CALL:
            yield node.start_pos, node.end_pos

    def mutate(self, node, index):
        name = _call(node)[0]
        code = node.get_code(include_prefix=False)
        head = "".join(c.get_code(include_prefix=False) for c in node.children[:-1])
        swapped = head[: len(head) - len(name)] + _SWAP_CALL[name]
        return _replace(node, swapped + code[len(head) :])

    @classmethod
    def examples(cls):
        return (Example("x = np.maximum(a, b)", "x = np.minimum(a, b)"),)


class KeepArgument(Operator):
    """``abs(x) -> (x)``; ``np.maximum(a, b) -> (a)`` or ``(b)``: one side of a bound dropped."""

    def mutation_positions(self, node):
        found = _call(node)
        if found and found[0] in _UNWRAP and found[1]:
            count = 1 if found[0] in ("abs", "sqrt", "clip") else len(found[1])
            for _ in range(count):
                yield node.start_pos, node.end_pos

    def mutate(self, node, index):
        arg = _call(node)[1][index]
        return _replace(node, "(" + arg.get_code(include_prefix=False) + ")")

    @classmethod
    def examples(cls):
        return (
            Example("x = np.abs(u)", "x = (u)"),
            Example("x = np.maximum(a, b)", "x = (b)", occurrence=1),
        )


class DropOperand(Operator):
    """``a | b -> a`` or ``b`` (also ``&``, ``and``, ``or``): one condition forgotten."""

    _TYPES = {"expr": "|", "and_expr": "&", "and_test": "and", "or_test": "or"}

    def mutation_positions(self, node):
        if node.type in self._TYPES and len(node.children) >= 3:
            for _ in node.children[::2]:
                yield node.start_pos, node.end_pos

    def mutate(self, node, index):
        operands = node.children[::2]
        op = f" {self._TYPES[node.type]} "
        kept = [o.get_code(include_prefix=False) for i, o in enumerate(operands) if i != index]
        return _replace(node, "(" + op.join(kept) + ")")

    @classmethod
    def examples(cls):
        return (Example("x = a | b", "x = (b)"), Example("x = a & b", "x = (a)", occurrence=1))


class SwapSibling(Operator):
    """A name replaced by its sibling: ``c.ca -> c.cb``, ``q_min -> q_max``, ``v0 -> v1``."""

    def mutation_positions(self, node):
        if node.type != "name" or node.value not in _SIBLINGS or node.is_definition():
            return
        parent = node.parent
        if parent.type == "argument" and parent.children[0] is node:  # keyword name in a call
            return
        if parent.type in ("param", "funcdef", "classdef", "import_from", "dotted_name"):
            return
        yield node.start_pos, node.end_pos

    def mutate(self, node, index):
        node.value = _SIBLINGS[node.value]
        return node

    @classmethod
    def examples(cls):
        return (Example("x = c.ca", "x = c.cb"),)


class ShortenSlice(Operator):
    """``x[a:b] -> x[a:b - 1]`` and ``x[a:b] -> x[a + 1:b]``: one element lost at an edge."""

    def mutation_positions(self, node):
        if node.type != "subscript":
            return
        colon = [i for i, c in enumerate(node.children) if c.type == "operator" and c.value == ":"]
        if len(colon) != 1:
            return
        lower, upper = node.children[: colon[0]], node.children[colon[0] + 1 :]
        for part in (lower, upper):
            if part and part[0].type != "sliceop":
                yield node.start_pos, node.end_pos

    def mutate(self, node, index):
        colon = next(i for i, c in enumerate(node.children) if c.type == "operator")
        lower = "".join(c.get_code(include_prefix=False) for c in node.children[:colon])
        upper = "".join(c.get_code(include_prefix=False) for c in node.children[colon + 1 :])
        which = [side for side, text in (("lower", lower), ("upper", upper)) if text][index]
        if which == "lower":
            lower = f"({lower}) + 1"
        else:
            upper = f"({upper}) - 1"
        new = parso.parse(f"x[{lower}:{upper}]").children[0].children[1].children[1]
        new.get_first_leaf().prefix = node.get_first_leaf().prefix
        return new

    @classmethod
    def examples(cls):
        return (Example("x = r[s : s + n]", "x = r[(s) + 1:s + n]"),)


OPERATORS = {
    op.__name__: op for op in (SwapCall, KeepArgument, DropOperand, SwapSibling, ShortenSlice)
}


class _Provider:
    """cosmic-ray operator provider of :data:`OPERATORS`."""

    def __iter__(self):
        return iter(OPERATORS)

    def __getitem__(self, name):
        return OPERATORS[name]


def register() -> None:
    """Make the operators available to cosmic-ray as ``ssmcheck/<name>`` (in this process)."""
    cosmic_ray.plugins.OPERATOR_PROVIDERS.setdefault("ssmcheck", _Provider())
