"""The ``groundres`` command line.

Each command lives in a module of this package with a ``register(subparsers)``
function; commands of other layers (``groundres derive``) are found through
the entry point group ``groundres.commands``. Registration is light: a
command module imports its analysis (pandas, Matplotlib, SciPy, CasADi, the
studies) inside its ``run`` functions, so that ``--help`` answers at once.

Bad input ends with one line ``groundres <command>: error: ...`` and exit
code 2. The library names its Python parameters in its errors
(``ValidationError.parameter``); :func:`main` replaces each by the flag that
set it, so the command line does not repeat the library's checks.
Warnings the library issues are printed as ``groundres <command>: warning:``.
"""

import argparse
import importlib
import os
import re
import sys
import warnings
from dataclasses import fields
from importlib.metadata import entry_points

from ..errors import GroundresError, ValidationError
from ..parameters import Model

#: Modules of this package that define commands, in the order of ``--help``.
COMMAND_MODULES = ("eigen", "report", "timedomain", "describing", "floquet", "lag", "design", "cache")


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors are one line and exit with code 2.

    Any argument that starts with ``-`` and then a digit, a point or
    ``inf``/``nan`` is a value, not an option: ``--roll0-deg -2:2:1``,
    ``--xi1 -1e-3`` and ``--amplitude-mm -1,2`` need no ``=`` (argparse alone
    takes only ``-2`` and ``-0.5`` for numbers).
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-(\d|\.\d|inf|nan)", re.IGNORECASE)

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser():
    """The ``groundres`` parser with every command registered."""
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


def _command_parser(parser, command):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices[command]
    raise LookupError(command)


def _flags(subparser):
    """``{dest: flag}`` of a command's options (the first long spelling; deprecated aliases skipped)."""
    flags = {}
    for action in subparser._actions:
        long = [s for s in action.option_strings if s.startswith("--")]
        if long and action.dest not in flags and not getattr(action, "deprecated_alias", False):
            flags[action.dest] = long[0]
    return flags


_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_MODEL_FIELDS = frozenset(f.name for f in fields(Model))


def translate(err, subparser, args):
    """The message of ``err`` with the Python parameter(s) it names replaced by the flag(s) that set them.

    The parameters are ``err.parameter`` or, when the library gave none, the
    word that starts the message. A parameter is translated when it is the
    ``dest`` of one of the command's options (``amplitude_mm`` ->
    ``--amplitude-mm``; a ``Model`` field set by ``--xi1`` -> ``--xi1``) and
    that option (or its default) gave the value; its first mention, the
    subject, becomes the flag. A
    ``Model`` field from ``--config`` is said to come from that file.
    """
    message = str(err)
    flags = _flags(subparser)
    names = err.parameters
    if not names:
        first = _IDENTIFIER.match(message)
        names = (first.group(),) if first else ()
    from_config = False
    for name in names:
        flag = flags.get(name)
        if flag is not None and getattr(args, name, None) is not None:
            message = re.sub(rf"(?<![\w-]){re.escape(name)}(?![\w-])", flag, message, count=1)
        elif name in _MODEL_FIELDS and getattr(args, "config", None):
            from_config = True
    if from_config and str(args.config) not in message:
        message += f" (in --config {args.config})"
    return message


def main(argv=None):
    """Run the command line; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as done:  # --help, or a usage error already reported in one line
        return done.code
    prefix = f"groundres {args.command}"
    # figures are written to files: no window, whatever display the shell has
    os.environ.setdefault("MPLBACKEND", "Agg")

    def show_warning(message, category, filename, lineno, file=None, line=None):
        print(f"{prefix}: warning: {message}", file=sys.stderr)

    with warnings.catch_warnings():
        warnings.simplefilter("default")  # each distinct warning once, deprecations included
        warnings.showwarning = show_warning
        try:
            code = args.run(args) or 0
            sys.stdout.flush()  # a closed pipe shows here, not as a traceback at exit
            return code
        except ValidationError as err:
            print(f"{prefix}: error: {translate(err, _command_parser(parser, args.command), args)}", file=sys.stderr)
            return 2
        except GroundresError as err:
            print(f"{prefix}: error: {err}", file=sys.stderr)
            return 1
        except KeyboardInterrupt:
            print(f"{prefix}: interrupted", file=sys.stderr)
            return 130
        except BrokenPipeError:
            # the reader of standard output went away (``groundres ... | head``): stop quietly, as
            # command-line tools do; what was written is what the reader took
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 141
