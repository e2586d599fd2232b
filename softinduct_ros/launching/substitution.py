"""``$(...)`` substitutions of ROS 2 launch files (the frontend grammar's common subset).

Supported: ``$(var NAME)``, ``$(env NAME [DEFAULT])``, ``$(find-pkg-share PKG)``,
``$(find-pkg-prefix PKG)``, ``$(dirname)`` (folder of the current launch file) and
``$(filename)`` (its full path). Substitutions nest (``$(find-pkg-share $(var pkg))``) and an
argument may be quoted (``$(env GREETING 'hello world')``). Not supported: ``eval``, ``command``,
``anon``, ``find-exec`` and backslash escapes; an unknown name is an error that lists these.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

from softinduct_ros.launching.errors import SubstitutionError

__all__ = ["SUPPORTED_SUBSTITUTIONS", "SubstitutionContext", "substitute"]

SUPPORTED_SUBSTITUTIONS = ("var", "env", "find-pkg-share", "find-pkg-prefix", "dirname", "filename")
_NAME_CHARS = frozenset("abcdefghijklmnopqrstuvwxyz-_")
_BLANKS = " \t\n"


@dataclass(frozen=True)
class SubstitutionContext:
    """What substitutions can see.

    Attributes:
        variables: launch arguments and ``let`` variables in scope.
        environ: the environment (``$(env ...)``).
        launch_file: the file being parsed (``$(dirname)``, ``$(filename)``).
        find_package_share: ``PKG -> <prefix>/share/PKG`` (raises a LaunchError when unknown).
        find_package_prefix: ``PKG -> <prefix>``.
    """

    variables: Mapping[str, str]
    environ: Mapping[str, str]
    launch_file: Path
    find_package_share: Callable[[str], Path]
    find_package_prefix: Callable[[str], Path]


def substitute(text: str, context: SubstitutionContext) -> str:
    """Return ``text`` with every ``$(...)`` replaced.

    Raises:
        SubstitutionError: malformed or unknown substitution, undefined variable, unset
            environment variable without default.
        PackageNotFoundError: ``find-pkg-*`` of an unknown package.
    """
    return _Reader(text, context).text_until("")


class _Reader:
    """Recursive-descent reader that evaluates substitutions as it goes."""

    def __init__(self, text: str, context: SubstitutionContext) -> None:
        self.text = text
        self.pos = 0
        self.context = context

    def text_until(self, stops: str) -> str:
        parts: list[str] = []
        while self.pos < len(self.text):
            if self.text.startswith("$(", self.pos):
                parts.append(self.substitution())
            elif self.text[self.pos] in stops:
                break
            else:
                parts.append(self.text[self.pos])
                self.pos += 1
        return "".join(parts)

    def substitution(self) -> str:
        start = self.pos
        self.pos += 2
        name_start = self.pos
        while self.pos < len(self.text) and self.text[self.pos] in _NAME_CHARS:
            self.pos += 1
        name = self.text[name_start:self.pos]
        args: list[str] = []
        while True:
            while self.pos < len(self.text) and self.text[self.pos] in _BLANKS:
                self.pos += 1
            if self.pos >= len(self.text):
                raise SubstitutionError(f"unterminated substitution {self.text[start:]!r}: add the closing ')'")
            char = self.text[self.pos]
            if char == ")":
                self.pos += 1
                return _evaluate(name, args, self.context)
            args.append(self._quoted(char) if char in "'\"" else self.text_until(_BLANKS + ")"))

    def _quoted(self, quote: str) -> str:
        opening = self.pos
        self.pos += 1
        value = self.text_until(quote)
        if self.pos >= len(self.text):
            raise SubstitutionError(f"unterminated quote in {self.text[opening:]!r}: add the closing {quote}")
        self.pos += 1
        return value


def _expect_args(name: str, args: list[str], minimum: int, maximum: int) -> None:
    if not minimum <= len(args) <= maximum:
        wanted = str(minimum) if minimum == maximum else f"{minimum} to {maximum}"
        raise SubstitutionError(f"$({name} ...) takes {wanted} argument(s), got {len(args)}: {args}")


def _variable(name: str, context: SubstitutionContext) -> str:
    if name not in context.variables:
        known = ", ".join(sorted(context.variables)) or "none"
        raise SubstitutionError(
            f"launch argument or variable {name!r} is not defined (defined here: {known}); "
            f"declare it with an 'arg' or 'let' entry, or pass {name}:=VALUE")
    return context.variables[name]


def _environment(args: list[str], context: SubstitutionContext) -> str:
    if args[0] in context.environ:
        return context.environ[args[0]]
    if len(args) == 2:
        return args[1]
    raise SubstitutionError(
        f"environment variable {args[0]!r} is not set: set it, or give a default: $(env {args[0]} DEFAULT)")


def _evaluate(name: str, args: list[str], context: SubstitutionContext) -> str:
    arity = {"var": (1, 1), "env": (1, 2), "find-pkg-share": (1, 1), "find-pkg-prefix": (1, 1),
             "dirname": (0, 0), "filename": (0, 0)}
    if name not in arity:
        raise SubstitutionError(
            f"unknown substitution $({name} ...); supported: {', '.join(SUPPORTED_SUBSTITUTIONS)}")
    _expect_args(name, args, *arity[name])
    if name == "var":
        return _variable(args[0], context)
    if name == "env":
        return _environment(args, context)
    if name == "find-pkg-share":
        return str(context.find_package_share(args[0]))
    if name == "find-pkg-prefix":
        return str(context.find_package_prefix(args[0]))
    path = context.launch_file.resolve()
    return str(path.parent if name == "dirname" else path)
