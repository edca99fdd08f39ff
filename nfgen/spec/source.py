"""Reading YAML with source positions.

The spec is composed (never constructed) with PyYAML's safe loader, so no tag can build an
object; each value keeps the line and column it came from, so that a later stage can point a
user at the exact place of a mistake.  Duplicate keys, anchors that blow up and non-standard
tags are refused here.
"""

from __future__ import annotations

import os
import re
import stat
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from nfgen.errors import Diagnostic, SpecError

#: Tags a spec may use; anything else (!!python/object, timestamps, binary, sets) is refused.
_SCALAR_TAGS = {
    "tag:yaml.org,2002:str": "string",
    "tag:yaml.org,2002:int": "integer",
    "tag:yaml.org,2002:float": "number",
    "tag:yaml.org,2002:bool": "boolean",
    "tag:yaml.org,2002:null": "null",
}
_MAP_TAG = "tag:yaml.org,2002:map"
_SEQ_TAG = "tag:yaml.org,2002:seq"



class SpecLoader(yaml.SafeLoader):
    """PyYAML's safe loader with YAML 1.2 numbers: ``1e6`` and ``2E-3`` are floats, as every
    engineer writes them (YAML 1.1 demands a dot, ``1.0e6``, and reads ``1e6`` as a string)."""


SpecLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"))

#: Composed nodes visited at most; an alias bomb ("billion laughs") stops here.
MAX_NODES = 100_000
#: Nesting of mappings and lists at most (a spec needs 5); PyYAML composes recursively.
MAX_DEPTH = 64
#: Bytes of spec read at most.
MAX_BYTES = 1_000_000


@dataclass(frozen=True)
class Mark:
    line: int
    column: int


@dataclass
class Located:
    """A YAML value with the position it came from.

    ``value`` is a str/int/float/bool/None for scalars, a ``dict[str, Located]`` for mappings
    (insertion order kept) and a ``list[Located]`` for sequences.
    """

    value: Any
    mark: Mark
    key_marks: dict[str, Mark] = field(default_factory=dict)
    #: the tag of a mapping where the reader allowed one (OpenCV's ``!!opencv-matrix``), else None
    tag: str | None = None

    @property
    def kind(self) -> str:
        if isinstance(self.value, dict):
            return "mapping"
        if isinstance(self.value, list):
            return "list"
        return type_name(self.value)


def type_name(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "boolean"
    if isinstance(value, int):
        return "integer"
    if isinstance(value, float):
        return "number"
    if isinstance(value, str):
        return "string"
    if isinstance(value, dict):
        return "mapping"
    if isinstance(value, list):
        return "list"
    return type(value).__name__


def plain(node: Located) -> Any:
    """The value without positions (mappings become dicts, sequences lists)."""
    if isinstance(node.value, dict):
        return {k: plain(v) for k, v in node.value.items()}
    if isinstance(node.value, list):
        return [plain(v) for v in node.value]
    return node.value


class _Composer:
    def __init__(self, file: str, mapping_tags: frozenset = frozenset()):
        self.file = file
        self.mapping_tags = mapping_tags
        self.visited = 0
        self.constructor = SpecLoader("")
        self.open: set[int] = set()      # the nodes being converted: an alias to one of them is a cycle

    def fail(self, mark, path: str, message: str, fix: str):
        raise SpecError([Diagnostic(self.file, mark.line + 1, mark.column + 1, path, message, fix)])

    def convert(self, node: yaml.Node, path: str) -> Located:
        self.visited += 1
        if self.visited > MAX_NODES:
            self.fail(node.start_mark, path, f"the document expands to more than {MAX_NODES} values",
                      "remove the anchors and aliases that repeat large parts of the spec")
        mark = Mark(node.start_mark.line + 1, node.start_mark.column + 1)
        if id(node) in self.open:
            self.fail(node.start_mark, path, "an alias refers to a node that contains it (a cycle)",
                      "replace the alias by the values it should stand for")
        if isinstance(node, yaml.ScalarNode):
            if node.tag not in _SCALAR_TAGS:
                self.fail(node.start_mark, path, f"the YAML tag {node.tag!r} is not allowed in a spec",
                          "write a plain number, string, boolean, list or mapping (no tags)")
            return Located(self.constructor.construct_object(node), mark)
        if isinstance(node, yaml.SequenceNode):
            if node.tag != _SEQ_TAG:
                self.fail(node.start_mark, path, f"the YAML tag {node.tag!r} is not allowed in a spec",
                          "write a plain list without a tag")
            self.open.add(id(node))
            out = Located([self.convert(item, f"{path}[{i}]") for i, item in enumerate(node.value)], mark)
            self.open.discard(id(node))
            return out
        if isinstance(node, yaml.MappingNode):
            if node.tag != _MAP_TAG and node.tag not in self.mapping_tags:
                allowed = "".join(f", or {t.replace('tag:yaml.org,2002:', '!!')}" for t in sorted(self.mapping_tags))
                self.fail(node.start_mark, path, f"the YAML tag {node.tag!r} is not allowed in "
                          f"{'this file' if self.mapping_tags else 'a spec'}",
                          f"write a plain mapping without a tag{allowed}")
            items: dict[str, Located] = {}
            key_marks: dict[str, Mark] = {}
            self.open.add(id(node))
            for key_node, value_node in node.value:
                if not isinstance(key_node, yaml.ScalarNode) or key_node.tag == "tag:yaml.org,2002:merge":
                    self.fail(key_node.start_mark, path, "a key must be a plain word (no merge keys, lists or mappings as keys)",
                              "write the key as a plain word such as `name`")
                if key_node.tag not in _SCALAR_TAGS:
                    self.fail(key_node.start_mark, path, f"the YAML tag {key_node.tag!r} is not allowed on a key",
                              "write the key as a plain word without a tag")
                key = self.constructor.construct_object(key_node)
                if not isinstance(key, str):
                    self.fail(key_node.start_mark, path, f"the key {key!r} is a {type_name(key)}, not a word",
                              "write keys as plain words; quote them if YAML reads them as numbers or booleans")
                sub = f"{path}.{key}" if path else key
                if key in items:
                    first = key_marks[key]
                    self.fail(key_node.start_mark, sub,
                              f"duplicate key (first given at line {first.line}, column {first.column})",
                              "keep one of the two entries and delete the other")
                key_marks[key] = Mark(key_node.start_mark.line + 1, key_node.start_mark.column + 1)
                items[key] = self.convert(value_node, sub)
            self.open.discard(id(node))
            return Located(items, mark, key_marks, node.tag if node.tag != _MAP_TAG else None)
        self.fail(node.start_mark, path, "unsupported YAML node", "write plain YAML")  # pragma: no cover
        raise AssertionError


def _line_column(text: str, index: int) -> tuple[int, int]:
    """1-based line and column of the character at ``index``."""
    line = text.count("\n", 0, index) + 1
    return line, index - (text.rfind("\n", 0, index) + 1) + 1


def _check_depth(text: str, file: str) -> None:
    """Refuse nesting deeper than MAX_DEPTH before composing (PyYAML's composer recurses)."""
    depth = 0
    for event in yaml.parse(text, Loader=SpecLoader):
        if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            depth += 1
            if depth > MAX_DEPTH:
                m = event.start_mark
                raise SpecError([Diagnostic(file, m.line + 1, m.column + 1, "",
                                            f"the document is nested more than {MAX_DEPTH} levels deep",
                                            "a spec needs a handful of levels; flatten the lists and mappings here")])
        elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            depth -= 1


def load_text(text: str, file: str, mapping_tags: frozenset = frozenset()) -> Located:
    """Compose ``text`` (a YAML document) into a `Located` tree; SpecError on any problem.
    ``mapping_tags``: the tags a mapping may carry besides the plain one (kept as `Located.tag`)."""
    if len(text.encode("utf-8", "surrogatepass")) > MAX_BYTES:
        raise SpecError([Diagnostic(file, 1, 1, "", f"the spec is larger than {MAX_BYTES} bytes",
                                    "a spec is a short description; split it or remove generated data")])
    bom = text.find("\ufeff", 1)
    if bom >= 0:
        line, column = _line_column(text, bom)
        raise SpecError([Diagnostic(file, line, column, "", "a byte-order mark (U+FEFF) in the middle of the file",
                                    "delete the invisible character here (it often comes from pasting two files together)")])
    try:
        _check_depth(text, file)
        nodes = list(yaml.compose_all(text, Loader=SpecLoader))
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line, column = (mark.line + 1, mark.column + 1) if mark else (1, 1)
        problem = exc.problem or exc.context or "invalid YAML"
        raise SpecError([Diagnostic(file, line, column, "", f"YAML syntax error: {problem}",
                                    "fix the YAML syntax at this position (indentation, colons, quotes, brackets)")]) from None
    except yaml.reader.ReaderError as exc:
        line, column = _line_column(text, exc.position)
        raise SpecError([Diagnostic(file, line, column, "", f"the character U+{exc.character if isinstance(exc.character, int) else ord(exc.character):04X} is not allowed in YAML",
                                    "delete the control character here (a spec is plain text)")]) from None
    except yaml.YAMLError as exc:
        raise SpecError([Diagnostic(file, 1, 1, "", f"YAML error: {exc}", "write the spec as valid UTF-8 YAML")]) from None
    if len(nodes) != 1 or nodes[0] is None:
        raise SpecError([Diagnostic(file, 1, 1, "", "expected exactly one YAML document holding a mapping",
                                    "write the spec as one mapping with keys such as `name:` and `camera:`")])
    composer = _Composer(file, frozenset(mapping_tags))
    try:
        return composer.convert(nodes[0], "")
    except RecursionError:
        raise SpecError([Diagnostic(file, 1, 1, "", "the document is nested too deeply",
                                    "flatten the spec")]) from None


def read_file(path: Path, limit: int, what: str, too_large_fix: str) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes (a spec, the URDF it names);
    SpecError for a missing, unreadable, non-regular or larger file.  ``what`` names it."""
    file = str(path)
    try:
        # O_NONBLOCK: opening a FIFO with no writer must not hang; only a regular file is read
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        try:
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                raise SpecError([Diagnostic(file, 1, 1, "", "not a regular file (a device, pipe or directory)",
                                            f"give the path of {what}")])
            with os.fdopen(fd, "rb", closefd=False) as fh:
                data = fh.read(limit + 1)
        finally:
            os.close(fd)
    except FileNotFoundError:
        raise SpecError([Diagnostic(file, 1, 1, "", "no such file", f"check the path of {what}")]) from None
    except OSError as exc:
        raise SpecError([Diagnostic(file, 1, 1, "", f"cannot read the file ({exc.strerror})",
                                    "check the path and its permissions")]) from None
    if len(data) > limit:
        raise SpecError([Diagnostic(file, 1, 1, "", f"the file is larger than {limit} bytes", too_large_fix)])
    return data


def load_file(path: str | Path) -> tuple[Located, str]:
    """Read and compose a spec file; returns the tree and the name used in messages."""
    path = Path(path)
    file = str(path)
    data = read_file(path, MAX_BYTES, "the spec", "a spec is a short description; split it or remove generated data")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        column = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise SpecError([Diagnostic(file, line, column, "", f"the file is not UTF-8 (byte 0x{data[exc.start]:02x})",
                                    "save the spec as UTF-8 text")]) from None
    return load_text(text, file), file
