"""The exceptions of groundres, in one place."""


class GroundresError(Exception):
    """Base class of the errors groundres raises on purpose."""


class ValidationError(GroundresError, ValueError):
    """An input is out of its allowed range; the message names it and the range.

    ``parameter`` is the Python name of the offending input (a function
    parameter or a ``Model`` field) when there is one: the message spells it
    that way, and the command line replaces it by the flag it came from.
    """

    def __init__(self, message, parameter=None):
        super().__init__(message)
        self.parameter = parameter


class GeneratedCodeError(GroundresError):
    """``generated/`` cannot be loaded (missing file, wrong CasADi)."""
