"""Exceptions raised by servotraj, shared by the C++ core and the Python layer.

``InputError`` means the caller passed something outside its domain (the CLI exits 2);
``NoSolutionError`` means the limits admit no plan or a budget ran out (the CLI exits 1).
"""
from ._core import InputError, NoSolutionError, ServotrajError

__all__ = ["ServotrajError", "InputError", "NoSolutionError", "exit_code"]


def exit_code(error: BaseException) -> int:
    """Exit status the CLI uses for ``error``: 1 for no solution, 2 for bad input."""
    return 1 if isinstance(error, NoSolutionError) else 2
