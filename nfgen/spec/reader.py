"""Typed reading of a `Located` tree, collecting diagnostics with file, line, key and fix.

A section reader raises `Invalid` after recording a diagnostic, so one bad section does not
hide the mistakes of the others; `Reader.diagnostics` holds everything that was found.
"""

from __future__ import annotations

import difflib
import keyword
import math
import re
from typing import Any, Callable, Iterable

from nfgen.errors import Diagnostic
from nfgen.spec.source import Located, Mark, type_name

#: Largest magnitude a spec number may have: beyond it a value is a typo, not a robot.
MAX_MAGNITUDE = 1e6

#: Reserved words of C99 (and C11's, and macros of math.h that a name could shadow) and Python.
C_RESERVED = frozenset("""
auto break case char const continue default do double else enum extern float for goto if inline
int long register restrict return short signed sizeof static struct switch typedef union unsigned
void volatile while _Bool _Complex _Imaginary _Alignas _Alignof _Atomic _Generic _Noreturn
_Static_assert _Thread_local bool true false NULL main errno math sin cos tan sqrt pow exp log
NAN INFINITY isfinite isnan isinf fabs atan2 size_t int32_t uint32_t int64_t uint64_t
""".split())
PY_RESERVED = frozenset(keyword.kwlist) | frozenset(keyword.softkwlist) | frozenset(
    "np numpy math self cls None True False print len range float int object type".split())

SPEC_NAME = re.compile(r"[a-z][a-z0-9_]*\Z")
SYMBOL_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")
MAX_NAME_LENGTH = 32


class Invalid(Exception):
    """Internal: the current section cannot be read further (its diagnostic is recorded)."""


class Reader:
    def __init__(self, file: str):
        self.file = file
        self.diagnostics: list[Diagnostic] = []
        self.marks: dict[str, Mark] = {}

    # -- recording ------------------------------------------------------------------------

    def note(self, mark: Mark, path: str, message: str, fix: str) -> None:
        self.diagnostics.append(Diagnostic(self.file, mark.line, mark.column, path, message, fix))

    def fail(self, mark: Mark, path: str, message: str, fix: str):
        self.note(mark, path, message, fix)
        raise Invalid(path)

    def section(self, fn: Callable[[], Any]) -> Any:
        """Run one section reader; None when it recorded a diagnostic."""
        try:
            return fn()
        except Invalid:
            return None

    def remember(self, node: Located, path: str) -> None:
        self.marks[path] = node.mark

    # -- structure ------------------------------------------------------------------------

    def mapping(self, node: Located, path: str, required: Iterable[str], optional: Iterable[str] = ()) -> dict[str, Located]:
        """A mapping with exactly the given keys; unknown keys get a "did you mean" suggestion."""
        self.remember(node, path)
        required, optional = list(required), list(optional)
        if not isinstance(node.value, dict):
            self.fail(node.mark, path, f"expected a mapping with keys {', '.join(required + optional)}, got a {node.kind}",
                      "write it as `key: value` lines indented under the key")
        allowed = required + optional
        bad = False
        for key in node.value:
            if key not in allowed:
                bad = True
                lowered = {k.lower(): k for k in allowed}
                close = difflib.get_close_matches(key.lower(), list(lowered), n=1, cutoff=0.6)
                hint = f"did you mean `{lowered[close[0]]}`?" if close else f"allowed keys here: {', '.join(allowed)}."
                self.note(node.key_marks[key], _join(path, key), "unknown key", f"{hint} Remove or rename the key.")
        for key in required:
            if key not in node.value:
                bad = True
                self.note(node.mark, _join(path, key), "missing required key", f"add `{key}:` under `{path or 'the top level'}`")
        if bad:
            raise Invalid(path)
        for key, value in node.value.items():
            self.remember(value, _join(path, key))
        return node.value

    def kind(self, node: Located, path: str, kinds: Iterable[str]) -> str:
        """The `kind:` of a mapping, one of ``kinds``."""
        kinds = list(kinds)
        if not isinstance(node.value, dict):
            self.fail(node.mark, path, f"expected a mapping with `kind:` one of {', '.join(kinds)}, got a {node.kind}",
                      f"write `{path.split('.')[-1]}:` as a mapping starting with `kind: {kinds[0]}`")
        if "kind" not in node.value:
            self.fail(node.mark, _join(path, "kind"), "missing required key", f"add `kind:` with one of {', '.join(kinds)}")
        value = node.value["kind"]
        if not isinstance(value.value, str) or value.value not in kinds:
            close = difflib.get_close_matches(str(value.value), kinds, n=1, cutoff=0.5)
            hint = f"did you mean `{close[0]}`? " if close else ""
            self.fail(value.mark, _join(path, "kind"), f"unknown kind {value.value!r}",
                      f"{hint}use one of: {', '.join(kinds)}")
        return value.value

    # -- scalars --------------------------------------------------------------------------

    def number(self, node: Located, path: str, *, gt=None, ge=None, lt=None, le=None, what: str = "a number",
               fix: str | None = None) -> float:
        """A finite real number of sane magnitude, within the given bounds."""
        self.remember(node, path)
        value = node.value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(node.mark, path, f"expected {what}, got a {node.kind} ({_show(value)})",
                      fix or "write a plain number such as 0.5 (without quotes)")
        if isinstance(value, float) and not math.isfinite(value):
            self.fail(node.mark, path, f"expected {what}, got {value}", fix or "write a finite number")
        if abs(value) > MAX_MAGNITUDE:
            self.fail(node.mark, path, f"expected {what} of magnitude at most {MAX_MAGNITUDE:g}, got {value!r}",
                      fix or "check the units and the exponent of this value")
        bounds = [(gt, lambda v, b: v > b, ">"), (ge, lambda v, b: v >= b, ">="),
                  (lt, lambda v, b: v < b, "<"), (le, lambda v, b: v <= b, "<=")]
        for bound, ok, sym in bounds:
            if bound is not None and not ok(value, bound):
                self.fail(node.mark, path, f"expected {what} {sym} {format_number(bound)}, got {format_number(value)}",
                          fix or f"choose a value {sym} {format_number(bound)}")
        return value

    def integer(self, node: Located, path: str, *, ge=None, le=None, what: str = "a whole number") -> int:
        self.remember(node, path)
        value = node.value
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(node.mark, path, f"expected {what}, got a {node.kind} ({_show(value)})", "write a whole number such as 3")
        if (ge is not None and value < ge) or (le is not None and value > le):
            self.fail(node.mark, path, f"expected {what} between {ge} and {le}, got {value}", f"choose a value from {ge} to {le}")
        return value

    def boolean(self, node: Located, path: str, *, fix: str) -> bool:
        """true or false (YAML's booleans; a 0/1 or a string is refused)."""
        self.remember(node, path)
        if not isinstance(node.value, bool):
            self.fail(node.mark, path, f"expected true or false, got {_show(node.value)}", fix)
        return node.value

    def string(self, node: Located, path: str, *, max_length: int = 200) -> str:
        self.remember(node, path)
        if not isinstance(node.value, str):
            self.fail(node.mark, path, f"expected a string, got a {node.kind} ({_show(node.value)})", "write text, quoted if needed")
        if len(node.value) > max_length:
            self.fail(node.mark, path, f"expected at most {max_length} characters, got {len(node.value)}", "shorten the text")
        return node.value

    def identifier(self, node: Located, path: str, *, pattern: re.Pattern = SYMBOL_NAME, what: str = "an identifier") -> str:
        """A name that may reach generated code: strict pattern, no reserved word, short."""
        self.remember(node, path)
        value = node.value
        if not isinstance(value, str):
            self.fail(node.mark, path, f"expected {what}, got a {node.kind} ({_show(value)})", "write a plain name such as `planar`")
        if not pattern.match(value) or len(value) > MAX_NAME_LENGTH:
            rule = "lower-case letters, digits and `_`, starting with a letter" if pattern is SPEC_NAME \
                else "letters, digits and `_`, starting with a letter"
            suggestion = _as_identifier(value, lower=pattern is SPEC_NAME)
            self.fail(node.mark, path, f"expected {what} ({rule}, at most {MAX_NAME_LENGTH} characters), got {value!r}",
                      f"rename it, for example to `{suggestion}`")
        if value in C_RESERVED or value in PY_RESERVED:
            self.fail(node.mark, path, f"{value!r} is a reserved word of C or Python", f"rename it, for example to `{value}_1`")
        return value

    def list_of(self, node: Located, path: str, item: Callable[[Located, str], Any], *, length: int | None = None,
                min_length: int = 1, max_length: int = 64, what: str = "items") -> list:
        self.remember(node, path)
        if not isinstance(node.value, list):
            self.fail(node.mark, path, f"expected a list of {what}, got a {node.kind} ({_show(node.value)})",
                      "write a list such as [0.1, 0.2, 0.3]")
        n = len(node.value)
        if length is not None and n != length:
            self.fail(node.mark, path, f"expected {length} {what}, got {n}", f"give exactly {length} {what}")
        if n < min_length or n > max_length:
            self.fail(node.mark, path, f"expected {min_length} to {max_length} {what}, got {n}",
                      f"give at least {min_length} and at most {max_length} {what}")
        out, bad = [], False
        for i, sub in enumerate(node.value):
            try:
                out.append(item(sub, f"{path}[{i}]"))
            except Invalid:
                bad = True
        if bad:
            raise Invalid(path)
        return out

    def numbers(self, node: Located, path: str, **kw) -> list[float]:
        bounds = {k: kw.pop(k) for k in ("gt", "ge", "lt", "le") if k in kw}
        return self.list_of(node, path, lambda n, p: self.number(n, p, **bounds), what="numbers", **kw)

    def matrix(self, node: Located, path: str, rows: int, cols: int) -> list[list[float]]:
        """A rows x cols matrix written as a list of rows; ragged rows are refused."""
        return self.list_of(node, path, lambda n, p: self.numbers(n, p, length=cols), length=rows,
                            what=f"rows of {cols} numbers")


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _show(value: Any) -> str:
    text = repr(value) if not isinstance(value, (dict, list)) else type_name(value)
    return text if len(text) <= 40 else text[:37] + "..."


def format_number(value: float) -> str:
    return f"{value:.6g}"


def _as_identifier(value: str, lower: bool) -> str:
    text = re.sub(r"[^A-Za-z0-9_]+", "_", value).strip("_") or "name"
    if not text[0].isalpha():
        text = "n_" + text
    text = text[:MAX_NAME_LENGTH]
    return text.lower() if lower else text
