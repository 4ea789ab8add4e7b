"""Type stubs for the compiled extension servotraj._core (kept in step by tests/python/test_stubs.py)."""
from typing import ClassVar

import numpy as np
import numpy.typing as npt

__version__: str

class ServotrajError(Exception): ...
class InputError(ServotrajError): ...
class NoSolutionError(ServotrajError): ...

class Result:
    Ok: ClassVar[Result]
    InvalidInput: ClassVar[Result]
    NoSolution: ClassVar[Result]
    BudgetExhausted: ClassVar[Result]
    @property
    def name(self) -> str: ...
    @property
    def value(self) -> int: ...
