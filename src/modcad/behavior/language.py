"""The behavior language: text → SPAG nodes, with a real grammar (lark, LALR), never ``eval``.

Examples (the paper's notation, plus action literals)::

    square: series(drive, turn, drive, turn, drive, turn, drive, turn)
    drive:  parallel(c1.drive, c2.drive)
    lift:   set(m1.tilt, 45deg, speed=30deg/s, timeout=2s)
    roll:   spin(m2.left, 90deg/s, for=3s)
    reach:  spin(m2.left, 90deg/s, until=m1.tilt >= 30deg)
    nudge:  move(m1.tilt, -10deg)            # relative to the angle at the start
    pause:  wait(0.5s)
    walk:   repeat(4, series(step, push))
    hold:   carry(50g, f1.m3, f2.m3)           # a payload held by these modules from now on
    let_go: drop(f1.m3, f2.m3)

Units: angles ``deg``/``rad``, times ``s``/``ms``, speeds ``deg/s``/``rad/s``,
masses ``kg``/``g``; a bare number is radians, seconds, rad/s or kilograms. Names are resolved by a
:class:`Resolver` (the configuration's behaviors and joints).
"""

from __future__ import annotations

import math
from typing import Protocol

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from modcad.behavior.nodes import (
    DEFAULT_TOLERANCE,
    Action,
    Carry,
    Condition,
    Drop,
    Named,
    Node,
    Parallel,
    Repeat,
    Series,
    Wait,
)
from modcad.errors import BehaviorError

GRAMMAR = r"""
?start: expr
?expr: call | name
call: NAME "(" [arg ("," arg)*] ")"
?arg: expr
    | quantity
    | keyword
    | condition
keyword: NAME "=" (quantity | condition)
condition: name COMPARE quantity
name: NAME ("." NAME)*
quantity: NUMBER UNIT?
UNIT.2: "deg/s" | "rad/s" | "deg" | "rad" | "ms" | "s" | "kg" | "g"
COMPARE: ">=" | "<=" | ">" | "<"
NAME: /[A-Za-z_][A-Za-z0-9_]*/
NUMBER: /[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?/
%import common.WS
%ignore WS
"""

_PARSER = Lark(GRAMMAR, parser="lalr", propagate_positions=True)
# Stated bounds, so that a behavior asks for no more than can be run and checked.
MAX_NESTING = 64  # calls inside calls: series(series(...)) (the library's deepest is 5)
MAX_DURATION = 86_400.0  # s: a wait, a spin's time or a timeout (one day)
MAX_REPEAT = 10_000
KEYWORDS = ("series", "parallel", "repeat", "set", "move", "spin", "wait", "carry", "drop")
_TOKEN_WORDS = {
    "NAME": "a name",
    "LPAR": "'('",
    "RPAR": "')'",
    "COMMA": "','",
    "EQUAL": "'='",
    "NUMBER": "a number",
    "UNIT": "a unit (deg, rad, s, ms, deg/s, rad/s, kg, g)",
    "COMPARE": "a comparison (>=, <=, >, <)",
    "DOT": "'.'",
    "$END": "the end of the text",
}
_ANGLE = {"deg": math.pi / 180, "rad": 1.0, None: 1.0}
_TIME = {"s": 1.0, "ms": 1e-3, None: 1.0}
_SPEED = {"deg/s": math.pi / 180, "rad/s": 1.0, None: 1.0}
_MASS = {"kg": 1.0, "g": 1e-3, None: 1.0}


class Resolver(Protocol):
    """What the language needs from a configuration."""

    def behavior(self, name: str, line: int, column: int) -> Named: ...

    def joint(self, name: str, line: int, column: int) -> str: ...

    def module(self, name: str, line: int, column: int) -> str: ...


def parse(text: str) -> Tree[Token]:
    """The syntax tree of a behavior text; a :class:`BehaviorError` says where and what was expected."""
    if not isinstance(text, str):
        raise BehaviorError(f"a behavior is text in the behavior language, got {type(text).__name__}", 1, 1)
    depth = 0
    for position, char in enumerate(text):  # before parsing: the parse tree is walked recursively
        depth += {"(": 1, ")": -1}.get(char, 0)
        if depth > MAX_NESTING:
            line = text.count("\n", 0, position) + 1
            column = position - (text.rfind("\n", 0, position) + 1) + 1
            raise BehaviorError(
                f"calls nested more than {MAX_NESTING} deep; name the inner parts as behaviors of their own", line, column
            )
    try:
        return _PARSER.parse(text)
    except UnexpectedInput as exc:
        raise _syntax_error(text, exc) from None


def rename_part(text: str, old: str, new: str) -> str:
    """Behavior text with every path that starts in part ``old`` (``old.m1.tilt``, ``old.open``) starting in
    ``new`` instead; everything else, spacing and comments of layout included, stays as written."""
    spans = [
        (first.start_pos, first.end_pos)
        for tree in parse(text).iter_subtrees()
        if tree.data == "name" and len(tree.children) > 1  # a part's path: instance, then more
        for first in tree.children[:1]
        if isinstance(first, Token) and str(first) == old and first.start_pos is not None and first.end_pos is not None
    ]
    for start, end in sorted(spans, reverse=True):
        text = text[:start] + new + text[end:]
    return text


def names_used(text: str) -> set[str]:
    """Every name a behavior text uses: behaviors (``open``), paths into parts (``f1.m1.pan``, ``c1.drive``)."""
    return {
        ".".join(str(token) for token in tree.children if isinstance(token, Token))
        for tree in parse(text).iter_subtrees()
        if tree.data == "name"
    }


def _syntax_error(text: str, exc: UnexpectedInput) -> BehaviorError:
    line, column = max(exc.line, 1), max(exc.column, 1)
    if isinstance(exc, UnexpectedCharacters):
        position = exc.pos_in_stream or 0
        found = repr(text[position]) if position < len(text) else "the end of the text"
        expected = sorted(_TOKEN_WORDS.get(t, t) for t in exc.allowed) if exc.allowed else []
    elif isinstance(exc, UnexpectedToken):
        found = "the end of the text" if exc.token.type == "$END" else repr(str(exc.token))
        expected = sorted({_TOKEN_WORDS.get(t, t) for t in exc.expected if not t.startswith("__")})
        if exc.token.type == "$END":
            line, column = text.count("\n") + 1, len(text.rsplit("\n", 1)[-1]) + 1
    elif isinstance(exc, UnexpectedEOF):
        found, expected = "the end of the text", sorted({_TOKEN_WORDS.get(t, t) for t in exc.expected})
        line, column = text.count("\n") + 1, len(text.rsplit("\n", 1)[-1]) + 1
    else:  # pragma: no cover - lark has no other kinds
        found, expected = "?", []
    wanted = f"; expected {' or '.join(expected)}" if expected else ""
    return BehaviorError(f"syntax error: found {found}{wanted}", line, column)


def build(text: str, resolver: Resolver) -> Node:
    """Parse ``text`` and resolve its names: one behavior graph."""
    return _Builder(resolver).node(parse(text))


class _Builder:
    def __init__(self, resolver: Resolver) -> None:
        self.resolver = resolver

    # --- helpers --------------------------------------------------------
    @staticmethod
    def _at(tree: Tree[Token] | Token) -> tuple[int, int]:
        if isinstance(tree, Token):
            return tree.line or 1, tree.column or 1
        return getattr(tree.meta, "line", 1), getattr(tree.meta, "column", 1)

    def _error(self, message: str, tree: Tree[Token] | Token) -> BehaviorError:
        line, column = self._at(tree)
        return BehaviorError(message, line, column)

    @staticmethod
    def _name(tree: Tree[Token]) -> str:
        return ".".join(str(t) for t in tree.children)

    def _quantity(self, tree: Tree[Token] | Token, kind: str, table: dict[str | None, float]) -> float:
        if not (isinstance(tree, Tree) and tree.data == "quantity"):
            raise self._error(f"expected {kind}, found {self._describe(tree)}", tree)
        number, *unit = tree.children
        name = str(unit[0]) if unit else None
        if name not in table:
            raise self._error(f"expected {kind}, found {number}{name}", tree)
        value = float(str(number)) * table[name]
        if not math.isfinite(value):
            raise self._error(f"expected {kind}, found {number}{name or ''}, which is not a finite number", tree)
        return value

    def _describe(self, tree: Tree[Token] | Token) -> str:
        if isinstance(tree, Token):
            return repr(str(tree))
        if tree.data == "name":
            return f"the name '{self._name(tree)}'"
        if tree.data == "call":
            return f"a call of {tree.children[0]}()"
        if tree.data == "condition":
            return "a condition"
        if tree.data == "quantity":
            return "".join(str(c) for c in tree.children)
        return tree.data

    # --- nodes ---------------------------------------------------------
    def node(self, tree: Tree[Token] | Token) -> Node:
        if isinstance(tree, Tree) and tree.data == "name":
            line, column = self._at(tree)
            return self.resolver.behavior(self._name(tree), line, column)
        if isinstance(tree, Tree) and tree.data == "call":
            return self._call(tree)
        raise self._error(f"expected a behavior (a name or a call), found {self._describe(tree)}", tree)

    def _call(self, tree: Tree[Token]) -> Node:
        head, *raw = tree.children
        function = str(head)
        args = [a for a in raw if a is not None]
        positional = [a for a in args if not (isinstance(a, Tree) and a.data == "keyword")]
        keywords: dict[str, Tree[Token] | Token] = {}
        for a in args:
            if isinstance(a, Tree) and a.data == "keyword":
                key = str(a.children[0])
                if key in keywords:
                    raise self._error(f"{function}(): '{key}' is given twice", a)
                keywords[key] = a.children[1]
        if function in ("series", "parallel"):
            self._no_keywords(function, keywords, tree)
            if not positional:
                raise self._error(f"{function}() needs at least one behavior", tree)
            items = tuple(self.node(a) for a in positional)
            return Series(items) if function == "series" else Parallel(items)
        if function == "repeat":
            self._no_keywords(function, keywords, tree)
            self._count(function, positional, 2, tree, "repeat(count, behavior)")
            count = self._quantity(positional[0], "a whole number of repetitions", {None: 1.0})
            if count < 1 or not count.is_integer() or count > MAX_REPEAT:
                raise self._error(f"repeat() needs a whole number from 1 to {MAX_REPEAT:,}, found {count:g}", positional[0])
            return Repeat(int(count), self.node(positional[1]))
        if function == "wait":
            self._no_keywords(function, keywords, tree)
            self._count(function, positional, 1, tree, "wait(duration)")
            duration = self._quantity(positional[0], "a duration (s or ms)", _TIME)
            if not 0 <= duration <= MAX_DURATION:
                raise self._error(
                    f"wait() needs a duration from 0 s to {MAX_DURATION:g} s (a day), found {duration:g} s", positional[0]
                )
            return Wait(duration)
        if function == "carry":
            self._no_keywords(function, keywords, tree)
            if len(positional) < 2:
                raise self._error("carry() takes a mass and the modules that hold it: carry(50g, f1.m3, f2.m3)", tree)
            mass = self._quantity(positional[0], "a mass (kg or g)", _MASS)
            if not mass > 0:
                raise self._error(f"carry() needs a mass above 0, found {mass:g} kg", positional[0])
            return Carry(mass=mass, modules=self._modules(function, positional[1:]))
        if function == "drop":
            self._no_keywords(function, keywords, tree)
            if not positional:
                raise self._error("drop() takes the modules that let go: drop(f1.m3, f2.m3)", tree)
            return Drop(modules=self._modules(function, positional))
        if function in ("set", "move"):
            return self._position(function, positional, keywords, tree)
        if function == "spin":
            return self._spin(positional, keywords, tree)
        raise self._error(f"unknown function '{function}'; functions are {', '.join(KEYWORDS)}", head)

    def _no_keywords(self, function: str, keywords: dict[str, Tree[Token] | Token], tree: Tree[Token]) -> None:
        if keywords:
            raise self._error(f"{function}() takes no keyword '{next(iter(keywords))}'", tree)

    def _count(self, function: str, positional: list, count: int, tree: Tree[Token], usage: str) -> None:  # type: ignore[type-arg]
        if len(positional) != count:
            raise self._error(f"{function}() takes {count} argument{'s' * (count > 1)}: {usage}", tree)

    def _joint(self, tree: Tree[Token] | Token) -> str:
        if not (isinstance(tree, Tree) and tree.data == "name"):
            raise self._error(f"expected a joint such as m1.tilt, found {self._describe(tree)}", tree)
        line, column = self._at(tree)
        return self.resolver.joint(self._name(tree), line, column)

    def _modules(self, function: str, trees: list) -> tuple[str, ...]:  # type: ignore[type-arg]
        out: list[str] = []
        for tree in trees:
            if not (isinstance(tree, Tree) and tree.data == "name"):
                raise self._error(f"{function}(): expected a module such as f1.m3, found {self._describe(tree)}", tree)
            line, column = self._at(tree)
            module = self.resolver.module(self._name(tree), line, column)
            if module in out:
                raise self._error(f"{function}(): module '{module}' is named twice", tree)
            out.append(module)
        return tuple(out)

    def _condition(self, tree: Tree[Token] | Token) -> Condition:
        if not (isinstance(tree, Tree) and tree.data == "condition"):
            raise self._error(f"expected a condition such as m1.tilt >= 30deg, found {self._describe(tree)}", tree)
        name, op, value = tree.children
        return Condition(self._joint(name), str(op), self._quantity(value, "an angle (deg or rad)", _ANGLE))  # type: ignore[arg-type]

    def _options(
        self, function: str, keywords: dict[str, Tree[Token] | Token], allowed: tuple[str, ...], tree: Tree[Token]
    ) -> None:
        for key, value in keywords.items():
            if key not in allowed:
                raise self._error(f"{function}() has no option '{key}'; options are {', '.join(allowed)}", value)

    def _timeout(self, keywords: dict[str, Tree[Token] | Token], key: str = "timeout") -> float | None:
        if key not in keywords:
            return None
        value = self._quantity(keywords[key], "a duration (s or ms)", _TIME)
        if not 0 <= value <= MAX_DURATION:
            raise self._error(f"'{key}' must be from 0 s to {MAX_DURATION:g} s (a day), found {value:g} s", keywords[key])
        return value

    def _position(self, function: str, positional: list, keywords: dict[str, Tree[Token] | Token], tree: Tree[Token]) -> Action:  # type: ignore[type-arg]
        self._count(function, positional, 2, tree, f"{function}(joint, angle, speed=, tolerance=, timeout=, until=)")
        self._options(function, keywords, ("speed", "tolerance", "timeout", "until"), tree)
        speed = self._quantity(keywords["speed"], "a speed (deg/s or rad/s)", _SPEED) if "speed" in keywords else None
        if speed is not None and speed <= 0:
            raise self._error(f"'speed' must be positive, found {speed:g} rad/s", keywords["speed"])
        tolerance = (
            self._quantity(keywords["tolerance"], "an angle (deg or rad)", _ANGLE)
            if "tolerance" in keywords
            else DEFAULT_TOLERANCE
        )
        if tolerance <= 0:
            raise self._error("'tolerance' must be positive", keywords["tolerance"])
        return Action(
            joint=self._joint(positional[0]),
            mode="position",
            target=self._quantity(positional[1], "an angle (deg or rad)", _ANGLE),
            speed=speed,
            tolerance=tolerance,
            until=self._condition(keywords["until"]) if "until" in keywords else None,
            timeout=self._timeout(keywords),
            relative=function == "move",
        )

    def _spin(self, positional: list, keywords: dict[str, Tree[Token] | Token], tree: Tree[Token]) -> Action:  # type: ignore[type-arg]
        self._count("spin", positional, 2, tree, "spin(joint, speed, for=, until=)")
        self._options("spin", keywords, ("for", "timeout", "until"), tree)
        if "for" in keywords and "timeout" in keywords:
            raise self._error("spin() takes 'for' or 'timeout', not both (they mean the same)", tree)
        timeout = self._timeout(keywords, "for") if "for" in keywords else self._timeout(keywords)
        until = self._condition(keywords["until"]) if "until" in keywords else None
        if timeout is None and until is None:
            raise self._error("spin() never ends: give it a duration (for=3s) or an interrupt (until=m1.tilt >= 30deg)", tree)
        return Action(
            joint=self._joint(positional[0]),
            mode="velocity",
            speed=self._quantity(positional[1], "a speed (deg/s or rad/s)", _SPEED),
            until=until,
            timeout=timeout,
        )
