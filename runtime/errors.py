"""The exceptions of groundres, in one place."""


class GroundresError(Exception):
    """Base class of the errors groundres raises on purpose."""


class ValidationError(GroundresError, ValueError):
    """An input is out of its allowed range; the message names it and the range."""


class GeneratedCodeError(GroundresError):
    """``generated/`` cannot be loaded (missing file, wrong CasADi)."""
