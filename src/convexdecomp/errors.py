"""Exceptions raised by convexdecomp.

Every error the library raises on purpose derives from :class:`ConvexDecompError`, so a
caller can catch one class. Messages name the offending argument or file, the bad value
and what to do instead.
"""

__all__ = ["ConvexDecompError", "InputError", "ParameterError", "DecompositionTimeout",
           "RobotError"]


class ConvexDecompError(Exception):
    """Root of every error raised by convexdecomp on purpose."""


class InputError(ConvexDecompError, ValueError):
    """The shape given cannot be read or is not a usable region (empty, unreadable, invalid)."""


class ParameterError(ConvexDecompError, ValueError):
    """An option has a value outside its allowed range or set of choices."""


class DecompositionTimeout(ConvexDecompError, TimeoutError):
    """The decomposition ran past the `timeout` it was given (checked between stages)."""


class RobotError(InputError):
    """A robot file (URDF, MJCF) cannot be used as it is: broken XML, a mesh that is
    missing or unreadable, a ``package://`` name that resolves nowhere. The message names
    the link (or body) and the file, and what to do; nothing has been written."""
