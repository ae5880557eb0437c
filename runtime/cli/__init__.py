"""The ``groundres`` command line.

Each command lives in a module of this package with a ``register(subparsers)``
function; commands of other layers (``groundres derive``) are found through
the entry point group ``groundres.commands``. Bad input ends with one line
``groundres <command>: error: ...`` and exit code 2.
"""

import argparse
import importlib
import re
import sys
import warnings
from importlib.metadata import entry_points

from ..errors import GroundresError, ValidationError

#: Modules of this package that define commands, in the order of ``--help``.
COMMAND_MODULES = ("eigen", "report", "timedomain", "lag")


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors are one line and exit with code 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser():
    parser = Parser(
        prog="groundres",
        description="Lag dynamics and ground resonance of a bearingless rotor with a nonlinear elastomeric damper.",
    )
    subparsers = parser.add_subparsers(dest="command", required=True, parser_class=Parser, metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(f"{__name__}.{name}").register(subparsers)
    for entry in entry_points(group="groundres.commands"):
        entry.load()(subparsers)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None):
    print(f"groundres: warning: {message}", file=sys.stderr)


def _in_flags(err, parser, command):
    """The message of ``err`` with its Python ``parameter`` spelled as the command's flag of that dest."""
    subparsers = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    flags = {a.dest: max(a.option_strings, key=len) for a in subparsers.choices[command]._actions if a.option_strings}
    if err.parameter not in flags:
        return str(err)
    return re.sub(rf"(?<![\w.-]){re.escape(err.parameter)}(?![\w-])", flags[err.parameter], str(err))


def main(argv=None):
    """Run the command line; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as done:  # --help, or a usage error already reported in one line
        return done.code
    warnings.showwarning = _show_warning
    try:
        return args.run(args) or 0
    except ValidationError as err:
        print(f"groundres {args.command}: error: {_in_flags(err, parser, args.command)}", file=sys.stderr)
        return 2
    except GroundresError as err:
        print(f"groundres {args.command}: error: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"groundres {args.command}: interrupted", file=sys.stderr)
        return 130
