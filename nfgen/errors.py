"""User-facing errors: every one carries a message the CLI prints without a traceback."""

from __future__ import annotations

from dataclasses import dataclass


class NfgenError(Exception):
    """Base of every error a user can cause; `message` is printed as is, exit code 2."""

    exit_code = 2

    @property
    def message(self) -> str:
        return str(self)


class UsageError(NfgenError):
    """Wrong command-line use (a missing file, conflicting options)."""


@dataclass(frozen=True)
class Diagnostic:
    """One problem in a spec: where it is, which key, what was expected, how to fix it."""

    file: str
    line: int
    column: int
    path: str
    message: str
    fix: str

    def format(self, severity: str = "error") -> str:
        where = f"{self.file}:{self.line}:{self.column}"
        key = self.path or "(top level)"
        return f"{where}: {severity}: {key}: {self.message}\n    fix: {self.fix}"


class DerivationError(NfgenError):
    """A valid spec whose derivation cannot go on (a generated function would be empty)."""


class SpecError(NfgenError):
    """A spec that cannot be used, with every diagnostic found in it."""

    def __init__(self, diagnostics: list[Diagnostic]):
        self.diagnostics = list(diagnostics)
        super().__init__("\n".join(d.format() for d in self.diagnostics))
