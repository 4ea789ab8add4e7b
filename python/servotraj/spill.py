"""Per-sample arrays kept in a temporary file instead of memory, read back a range at a time.

A whole program's plan keeps what its samples are written from (each motion block's arc
lengths: one double a sample, 188 MB for a 13 h program at T = 2 ms) until trajectory.csv, the
verification and the plots have written them. :class:`Spill` keeps such arrays in one
unnamed temporary file (removed when it is closed or collected) and gives back any range of
one with ``os.pread``: what is read back is a copy of the stored bytes (the same doubles), and
no page of the file is ever mapped, so none of it counts in the process's resident memory.
Arrays below :data:`SPILL_MIN_ITEMS` stay in memory (a file read per piece would cost more than
they take).
"""
from __future__ import annotations

import os
import tempfile
import threading
import weakref
from typing import Any, Union

import numpy as np

__all__ = ["Spill", "Spilled", "SPILL_MIN_ITEMS"]

#: Arrays of fewer items than this are kept in memory.
SPILL_MIN_ITEMS = 1 << 16


class Spilled:
    """One array in a :class:`Spill`: its length, dtype and trailing shape, read back by slicing
    (``x[lo:hi]``, a new array; steps other than 1 are refused) or ``x[-1:]``."""

    def __init__(self, spill: "Spill", offset: int, shape: tuple, dtype: np.dtype):
        self._spill, self._offset, self.shape, self.dtype = spill, offset, shape, dtype
        self._row_bytes = int(np.prod(shape[1:], dtype=np.int64)) * dtype.itemsize

    @property
    def size(self) -> int:
        """Items in all, as ndarray.size."""
        return int(np.prod(self.shape, dtype=np.int64))

    def __len__(self) -> int:
        return self.shape[0]

    def __getitem__(self, key: slice) -> np.ndarray:
        if not isinstance(key, slice):
            raise TypeError("a spilled array is read back by a slice of its rows")
        lo, hi, step = key.indices(self.shape[0])
        if step != 1:
            raise ValueError("a spilled array is read back in ranges of consecutive rows")
        hi = max(hi, lo)
        out = np.empty((hi - lo,) + tuple(self.shape[1:]), dtype=self.dtype)
        self._spill.read_into(out, self._offset + lo * self._row_bytes)
        return out


class Spill:
    """An unnamed temporary file of arrays, appended once and read back by range from any thread."""

    def __init__(self) -> None:
        self._file = tempfile.TemporaryFile(prefix="servotraj-samples-")
        self._fd = self._file.fileno()
        # Closed (and so removed) when the Spill is collected: the plan's writers hold it until then.
        self._closer = weakref.finalize(self, self._file.close)
        self._end = 0
        self._lock = threading.Lock()

    def keep(self, array: np.ndarray) -> Union[np.ndarray, Spilled]:
        """``array`` written to the file (a :class:`Spilled` to read it back), or itself when small."""
        array = np.ascontiguousarray(array)
        if array.size < SPILL_MIN_ITEMS or array.ndim == 0:
            return array
        return Spilled(self, self.append(array), array.shape, array.dtype)

    def append(self, array: np.ndarray) -> int:
        """Write ``array``'s bytes at the end of the file; returns where they start (see :meth:`view`)."""
        data = memoryview(np.ascontiguousarray(array)).cast("B")
        with self._lock:
            offset = self._end
            done = 0
            while done < len(data):
                done += os.pwrite(self._fd, data[done:], offset + done)
            self._end += len(data)
        return offset

    def view(self, offset: int, shape: tuple, dtype: Any = float) -> Spilled:
        """The array of ``shape`` stored from ``offset`` (by one or more :meth:`append` calls)."""
        return Spilled(self, offset, tuple(int(d) for d in shape), np.dtype(dtype))

    def read_into(self, out: np.ndarray, offset: int) -> None:
        """Fill ``out`` (contiguous) with the bytes stored from ``offset``."""
        view = memoryview(out).cast("B")
        done = 0
        while done < len(view):
            got = os.preadv(self._fd, [view[done:]], offset + done)
            if got <= 0:
                raise OSError(f"servotraj: the temporary file of samples ended {len(view) - done} bytes early")
            done += got

    def close(self) -> None:
        """Remove the file (the arrays in it can no longer be read)."""
        self._closer()
