"""The exceptions and warnings of groundres, in one place."""

import warnings


class GroundresError(Exception):
    """Base class of the errors groundres raises on purpose."""


class ValidationError(GroundresError, ValueError):
    """An input is out of its allowed range; the message names it and the range.

    ``parameter`` is the Python name of the offending input (a function
    parameter or a ``Model`` field), or a tuple of names when the message is
    about several together, when there is one: the message spells it that
    way, and the command line replaces it by the flag it came from.
    """

    def __init__(self, message, parameter=None):
        super().__init__(message)
        self.parameter = parameter

    @property
    def parameters(self):
        """``parameter`` as a tuple of names (empty when there is none)."""
        if self.parameter is None:
            return ()
        return (self.parameter,) if isinstance(self.parameter, str) else tuple(self.parameter)


class OutputError(GroundresError):
    """A result could not be written (full disk, vanished folder, ...); the message names the file."""


class GeneratedCodeError(GroundresError):
    """``generated/`` cannot be loaded (missing file, wrong CasADi)."""


class GroundresWarning(UserWarning):
    """A result that holds but needs a caveat: extrapolated elastomer, empty rows and why."""


def warn(notes, stacklevel=2):
    """Issue each of ``notes`` as a :class:`GroundresWarning`.

    ``stacklevel`` as for ``warnings.warn`` counted from the function that
    calls this one (2: the warning points at that function's caller).
    """
    for note in notes:
        warnings.warn(note, GroundresWarning, stacklevel=stacklevel + 1)
