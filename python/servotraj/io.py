"""Output files: written whole or not at all, and input files read within bounds.

Every planning command stages its whole plan folder beside DIR and swaps it in with one rename
under a lock, only once the plan has been verified: a failed, killed or concurrent run leaves
either the old plan or the new one, never a mix, and nothing from an earlier plan survives.
A folder servotraj writes holds ``.servotraj`` (the names it wrote); an existing ``--out`` that
holds anything else is refused unless ``--force`` is given.
"""
from __future__ import annotations

import contextlib
import contextvars
import ctypes
import ctypes.util
import errno
import fcntl
import hashlib
import json
import math
import os
import re
import shutil
import signal
import stat
import tempfile
import warnings
from pathlib import Path
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .errors import InputError

__all__ = ["atomic_output", "write_csv", "CsvWriter", "read_csv", "read_csv_chunks", "MAX_STREAMED_PLAN_BYTES",
           "write_json", "read_json", "jsonable", "read_plan", "read_plan_summary",
           "read_input_bytes", "force_overwrite", "MANIFEST", "SOURCE_PREFIX", "file_sha256",
           "MAX_INPUT_BYTES", "MAX_PLAN_BYTES"]

#: The file that marks a folder as written by servotraj, listing what it wrote.
MANIFEST = ".servotraj"
#: Name stem of the copy of a plan's locus source kept in its folder (the suffix is the source's).
SOURCE_PREFIX = "locus_source"
#: Largest locus, G-code or config file read (bytes).
MAX_INPUT_BYTES = 32 * 2 ** 20
#: Largest trajectory.csv or summary.json read back whole (bytes).
MAX_PLAN_BYTES = 1024 * 2 ** 20
#: Largest trajectory.csv read back in pieces (:func:`read_csv_chunks`: a whole program's, whose memory
#: does not grow with it): 64 GiB, about 470 M samples (650 h at T = 5 ms); only the time grows.
MAX_STREAMED_PLAN_BYTES = 64 * 2 ** 30
#: Bytes of CSV text parsed at a time by read_csv_chunks (about 60 000 rows of a program plan).
_CSV_READ_BYTES = 8 * 2 ** 20

_FORCE: contextvars.ContextVar[bool] = contextvars.ContextVar("servotraj_force", default=False)
# Staging and old folders beside DIR: short names (a 250-character DIR still fits), with the pid so a
# later run can sweep what a killed run left.
_STAGE = re.compile(r"^\.st-(?:partial|old)-(\d+)-")
_BLOCK = {signal.SIGINT, signal.SIGTERM, signal.SIGHUP}


@contextlib.contextmanager
def force_overwrite(force: bool = True) -> Iterator[None]:
    """Within the block, :func:`atomic_output` replaces an ``--out`` holding files servotraj did not write."""
    token = _FORCE.set(bool(force))
    try:
        yield
    finally:
        _FORCE.reset(token)


def _open_regular(path: Path, what: str, max_bytes: int) -> int:
    """A descriptor of ``path`` opened for reading without blocking; InputError naming the file for
    one that cannot be opened, is not a regular file, or is larger than ``max_bytes``."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as e:
        raise InputError(f"{path}: cannot read {what}: {e.strerror or e}") from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise InputError(f"{path}: cannot read {what}: Is a directory")
        if not stat.S_ISREG(st.st_mode):
            raise InputError(f"{path}: cannot read {what}: not a regular file")
        if st.st_size > max_bytes:
            raise InputError(f"{path}: {what} is {st.st_size / 2 ** 20:.1f} MB, more than the "
                             f"{max_bytes / 2 ** 20:.0f} MB servotraj reads")
    except BaseException:
        os.close(fd)
        raise
    return fd


def read_input_bytes(path: Path | str, what: str, max_bytes: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of a regular file of at most ``max_bytes``; a FIFO, device, folder or larger file
    is refused (InputError naming the file) without blocking or reading it."""
    path = Path(path)
    fd = _open_regular(path, what, max_bytes)
    try:
        chunks, total = [], 0
        while True:
            try:
                chunk = os.read(fd, 1 << 20)
            except OSError as e:
                raise InputError(f"{path}: cannot read {what}: {e.strerror or e}") from None
            if not chunk:
                break
            total += len(chunk)
            if total > max_bytes:  # grew while being read
                raise InputError(f"{path}: {what} is more than the {max_bytes / 2 ** 20:.0f} MB servotraj reads")
            chunks.append(chunk)
        return b"".join(chunks)
    finally:
        os.close(fd)


def file_sha256(path: Path | str) -> str:
    """Hex SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _is_ours(folder: Path) -> Tuple[bool, List[str]]:
    """(written by servotraj, names in it that servotraj did not write)."""
    names = sorted(os.listdir(folder))
    if not names:
        return True, []
    try:
        listed = set(json.loads((folder / MANIFEST).read_text(encoding="utf-8")).get("files", []))
    except (OSError, ValueError, AttributeError, RecursionError):
        return False, names
    return True, [n for n in names if n != MANIFEST and n not in listed]


def _refuse_foreign(out: Path, merge: bool) -> None:
    # Merging replaces only the staged names (a folder among them is refused), so it touches nothing else.
    if merge or not out.exists() or _FORCE.get():
        return
    ours, foreign = _is_ours(out)
    if foreign:
        shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3 else "")
        raise InputError(f"--out {out}: holds files servotraj did not write ({shown}); "
                         f"give an empty or new folder, or --force to replace it")


def _check_out(out_dir: Path | str) -> Path:
    raw = os.fspath(out_dir)
    if raw == "":
        raise InputError("--out: empty; name a folder")
    out = Path(os.path.abspath(raw))
    if out.is_symlink():
        raise InputError(f"--out {raw}: is a symbolic link; name the folder itself")
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {raw}: exists and is not a folder")
    if out.parent == out:
        raise InputError(f"--out {raw}: is the file-system root")
    try:
        cwd = Path.cwd().resolve()
        real = out.resolve()
    except (OSError, RuntimeError) as e:
        raise InputError(f"--out {raw}: cannot resolve the path: {e}") from None
    if real == cwd or real in cwd.parents:
        raise InputError(f"--out {raw}: is the current folder or holds it; name a folder below it")
    if len(out.name.encode()) > 255:
        raise InputError(f"--out {raw}: the name is longer than 255 bytes")
    return out


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _sweep(parent: Path) -> None:
    """Remove staging folders that a killed run (its pid gone) left in ``parent``."""
    try:
        names = os.listdir(parent)
    except OSError:
        return
    for name in names:
        m = _STAGE.match(name)
        if m and int(m.group(1)) != os.getpid() and not _pid_alive(int(m.group(1))):
            path = parent / name
            if path.is_dir() and not path.is_symlink():
                shutil.rmtree(path, ignore_errors=True)
            else:
                with contextlib.suppress(OSError):
                    path.unlink()


_RENAME_EXCHANGE = 2
_libc = None


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths in one step (Linux renameat2 RENAME_EXCHANGE); False where not supported."""
    global _libc
    if _libc is None:
        try:
            _libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
            _libc.renameat2  # noqa: B018 - raises AttributeError where absent
        except (OSError, AttributeError):
            _libc = False
    if _libc is False:
        return False
    AT_FDCWD = -100
    rc = _libc.renameat2(AT_FDCWD, os.fsencode(a), AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE)
    if rc == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP if hasattr(errno, "ENOTSUP") else errno.EINVAL):
        return False
    raise OSError(err, os.strerror(err), str(b))


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Hold Ctrl-C and SIGTERM until the block ends (they are delivered then), so that a swap and its
    clean-up are never cut in half."""
    try:
        old = signal.pthread_sigmask(signal.SIG_BLOCK, _BLOCK)
    except (ValueError, OSError, AttributeError):  # not the main thread, or no such call
        yield
        return
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


@contextlib.contextmanager
def _locked(parent: Path) -> Iterator[None]:
    fd = os.open(parent, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _write_manifest(folder: Path, extra: Sequence[str] = ()) -> None:
    names = sorted(set([n for n in os.listdir(folder) if n != MANIFEST] + list(extra)))
    (folder / MANIFEST).write_text(json.dumps({"written_by": "servotraj", "files": names}, indent=1) + "\n",
                                   encoding="utf-8")


def record_written(folder: Path | str, name: str) -> None:
    """Add ``name`` (a file servotraj wrote into an existing plan folder, e.g. animation.gif) to its manifest."""
    folder = Path(folder)
    if (folder / MANIFEST).is_file():
        _write_manifest(folder, [name])


def _umask() -> int:
    mask = os.umask(0o22)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_output(out_dir: Path | str, merge: bool = False) -> Iterator[Path]:
    """Yield an empty staging folder; on success it becomes ``out_dir`` in one rename, under a lock.

    The old folder stays in place until the swap and is removed after it, so nothing of an earlier
    plan survives. With ``merge``, the staged files replace only those of the same name (for files
    beside plan folders, such as the demo's tables). An existing ``out_dir`` holding files servotraj
    did not write is refused unless :func:`force_overwrite` is in effect. A plan whose summary.json
    names a locus file gets a copy of it and its hash (:func:`keep_locus_source`).
    """
    out = _check_out(out_dir)
    _refuse_foreign(out, merge)  # early, before any planning time is spent
    parent = out.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        _sweep(parent)
        stage = Path(tempfile.mkdtemp(prefix=f".st-partial-{os.getpid()}-", dir=parent))
        os.chmod(stage, 0o777 & ~_umask())
    except OSError as e:
        raise InputError(f"--out {out_dir}: cannot write there: {e.strerror or e}") from None
    try:
        yield stage
        if (stage / "summary.json").is_file():
            keep_locus_source(stage)
        with _signals_held(), _locked(parent):
            _refuse_foreign(out, merge)  # again under the lock: another writer may have been first
            if merge:
                out.mkdir(exist_ok=True)
                for item in sorted(stage.iterdir()):
                    target = out / item.name
                    if target.is_dir() and not target.is_symlink():
                        raise InputError(f"--out {out_dir}: {target.name} is a folder; servotraj writes a file there")
                    os.replace(item, target)
                _write_manifest(out)
            else:
                _write_manifest(stage)
                if not out.exists():
                    os.rename(stage, out)
                elif not _exchange(stage, out):
                    old = Path(tempfile.mkdtemp(prefix=f".st-old-{os.getpid()}-", dir=parent))
                    os.replace(out, old / "x")
                    os.rename(stage, out)
                    shutil.rmtree(old, ignore_errors=True)
            shutil.rmtree(stage, ignore_errors=True)  # after an exchange: the old plan
    except OSError as e:
        raise InputError(f"--out {out_dir}: cannot write there: {e.strerror or e}") from None
    finally:
        with _signals_held():
            shutil.rmtree(stage, ignore_errors=True)


#: Where a summary.json may name a locus file: (table, key) pairs, "" for the top level.
_LOCUS_FIELDS = (("locus", "locus"), ("limits", "locus"), ("cooperative", "locus"), ("locus_spec", "locus"))


def keep_locus_source(folder: Path) -> None:
    """Copy the locus file named in ``folder``/summary.json into the folder as ``locus_source<suffix>``
    and record its SHA-256 under ``source``, so that the folder stands alone (``servotraj verify`` uses
    the copy). Built-in loci (no file) are left as they are."""
    summary_path = folder / "summary.json"
    try:
        summary = json.loads(summary_path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return
    if not isinstance(summary, dict) or "source" in summary:
        return
    path = None
    for table, key in _LOCUS_FIELDS:
        node = summary.get(table)
        value = node.get(key) if isinstance(node, dict) else None
        if isinstance(value, str) and Path(value).is_absolute() and Path(value).is_file():
            path = Path(value)
            break
    if path is None:
        return
    data = read_input_bytes(path, "locus file")
    copy = f"{SOURCE_PREFIX}{path.suffix.lower()}"
    (folder / copy).write_bytes(data)
    summary["source"] = {"locus": str(path), "copy": copy, "sha256": hashlib.sha256(data).hexdigest()}
    write_json(summary_path, summary)


#: Rows formatted per call of the core's CSV writer.
_CSV_BLOCK_ROWS = 65536


def write_csv(path: Path | str, header: Sequence[str], columns: Sequence[Any], precision: int = 12) -> None:
    """Write equal-length columns under ``header`` as CSV with ``precision`` significant digits."""
    cols = [np.asarray(c, dtype=float).reshape(-1) for c in columns]
    if len(cols) != len(header):
        raise ValueError(f"{len(header)} header names for {len(cols)} columns")
    rows = cols[0].size if cols else 0
    if any(c.size != rows for c in cols):
        raise ValueError("columns of different lengths")
    # The same bytes as np.savetxt(fmt="%.{precision}g", delimiter=","), formatted in the core (a
    # whole program's millions of rows took savetxt tens of seconds), a block of rows at a time so
    # that neither the text nor the stacked rows are ever held whole (a 2.6 M-row program's
    # columns stacked at once were 166 MB more).
    from . import _core

    with open(path, "wb") as f:
        f.write((",".join(header) + "\n").encode("utf-8"))
        for first in range(0, rows, _CSV_BLOCK_ROWS):
            block = np.column_stack([c[first:first + _CSV_BLOCK_ROWS] for c in cols])
            f.write(_core.csv_rows(block, int(precision)))


class CsvWriter:
    """:func:`write_csv` a piece at a time: the header once, then each call's rows (the same bytes
    as one call with the pieces' columns joined; nothing is held between calls)."""

    def __init__(self, path: Path | str, header: Sequence[str], precision: int = 12):
        self.header, self.precision = list(header), int(precision)
        self.rows = 0  #: rows written so far
        self._file = open(path, "wb")
        self._file.write((",".join(self.header) + "\n").encode("utf-8"))

    def write(self, columns: Sequence[Any]) -> None:
        """Append equal-length columns, in header order."""
        from . import _core

        cols = [np.asarray(c, dtype=float).reshape(-1) for c in columns]
        if len(cols) != len(self.header):
            raise ValueError(f"{len(self.header)} header names for {len(cols)} columns")
        rows = cols[0].size if cols else 0
        if any(c.size != rows for c in cols):
            raise ValueError("columns of different lengths")
        for first in range(0, rows, _CSV_BLOCK_ROWS):
            block = np.column_stack([c[first:first + _CSV_BLOCK_ROWS] for c in cols])
            self._file.write(_core.csv_rows(block, self.precision))
        self.rows += rows

    def close(self) -> None:
        """Flush and close the file."""
        self._file.close()

    def __enter__(self) -> "CsvWriter":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


# The ASCII characters other than '\n' at which str.splitlines ends a line.
_OTHER_BREAKS = re.compile(rb"[\r\x0b\x0c\x1c\x1d\x1e]")


def _peel_header(text: bytes) -> Optional[Tuple[List[str], bytes]]:
    """(the header names, the text after the header line) when the first line of ``text`` is ASCII
    and ended by '\n' alone (so splitlines would cut it there too); None otherwise."""
    end = text.find(b"\n")
    if end < 0 or not text[:end].isascii() or _OTHER_BREAKS.search(text, 0, end):
        return None
    return text[:end].decode("ascii").strip().split(","), text[end + 1:]


def _fast_rows(text: bytes, columns: int) -> Optional[np.ndarray]:
    """The rows of ``text`` as the core reads the writer's text (:func:`_core.csv_parse_rows`), or
    None where any line is written otherwise: then the general reader (np.loadtxt) reads it, with
    its refusals and messages."""
    from . import _core

    return _core.csv_parse_rows(text, columns) if text else None


def read_csv_chunks(path: Path | str, max_bytes: Optional[int] = None) -> Iterator[Dict[str, np.ndarray]]:
    """A CSV written by :func:`write_csv` as dicts of column name -> numpy array, a few MB of text
    at a time, for a file of at most ``max_bytes`` (default MAX_STREAMED_PLAN_BYTES): whole rows,
    and the rows of all the pieces are those :func:`read_csv` returns at once.

    Raises InputError naming the file for a file that is not regular or larger than ``max_bytes``,
    and for an empty file, a missing header, no data rows, ragged rows or a value that is no number
    (as :func:`read_plan` words them)."""
    path = Path(path)
    max_bytes = MAX_STREAMED_PLAN_BYTES if max_bytes is None else max_bytes

    def bad(why: Any) -> InputError:
        return InputError(f"{path}: not a servotraj trajectory: {why}")

    with os.fdopen(_open_regular(path, "CSV file", max_bytes), "rb") as f:
        total = 0
        header: List[str] = []
        rest = b""
        rows = 0
        start = 0  # the file's byte offset of ``text``, so that a decode error names its byte in the file
        while True:
            try:
                block = f.read(_CSV_READ_BYTES)
            except OSError as e:
                raise InputError(f"{path}: cannot read CSV file: {e.strerror or e}") from None
            total += len(block)
            if total > max_bytes:  # grew while being read
                raise InputError(f"{path}: CSV file is more than the {max_bytes / 2 ** 20:.0f} MB servotraj reads")
            text = rest + block
            cut = text.rfind(b"\n") + 1 if block else len(text)
            text, rest = text[:cut], text[cut:]
            begun, start = start, start + len(text)
            if not header:
                peeled = _peel_header(text)
                if peeled is not None:
                    header, body = peeled
                    begun += len(text) - len(body)
                    text = body
                    if not all(name.strip() for name in header):
                        raise bad("no header line")
            if header:
                data = _fast_rows(text, len(header))
                if data is not None:  # the writer's own text: the rows np.loadtxt would give, to the bit
                    rows += data.shape[0]
                    yield {name: data[:, i] for i, name in enumerate(header)}
                    if not block:
                        break
                    continue
            try:
                lines = text.decode("utf-8").splitlines()
            except UnicodeDecodeError as e:
                raise bad(f"byte {begun + e.start} of the file ({text[e.start:e.start + 1]!r}) is not UTF-8") from None
            if not header:
                if not lines:
                    if not block:
                        raise bad("no header line")
                    continue
                header = lines[0].strip().split(",")
                lines = lines[1:]
                if not all(name.strip() for name in header):
                    raise bad("no header line")
            data_rows = [line for line in lines if line.strip()]
            if data_rows:
                try:
                    with warnings.catch_warnings():
                        warnings.simplefilter("error")
                        data = np.loadtxt(data_rows, delimiter=",", ndmin=2)
                except (ValueError, UserWarning) as e:
                    raise bad(e) from None
                if data.shape[1] != len(header):
                    raise bad(f"{len(header)} header names for {data.shape[1]} columns")
                rows += data.shape[0]
                yield {name: data[:, i] for i, name in enumerate(header)}
            if not block:
                break
        if not rows:
            raise bad("no data rows")


def read_csv(path: Path | str, max_bytes: int = MAX_PLAN_BYTES) -> dict:
    """Read a CSV written by :func:`write_csv` into a dict of column name -> numpy array.

    Raises ValueError for an empty file, a missing header, no data rows or ragged rows, and
    InputError for a file that is not regular or larger than ``max_bytes``.
    """
    text = read_input_bytes(path, "CSV file", max_bytes)
    peeled = _peel_header(text)
    if peeled is not None and all(name.strip() for name in peeled[0]):
        data = _fast_rows(peeled[1], len(peeled[0]))
        if data is not None and data.shape[0]:
            return {name: data[:, i] for i, name in enumerate(peeled[0])}
    lines = text.decode("utf-8").splitlines()
    header = (lines[0] if lines else "").strip().split(",")
    rows = [line for line in lines[1:] if line.strip()]
    if not header or not all(name.strip() for name in header):
        raise ValueError("no header line")
    if not rows:
        raise ValueError("no data rows")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        data = np.loadtxt(rows, delimiter=",", ndmin=2)
    if data.shape[1] != len(header):
        raise ValueError(f"{len(header)} header names for {data.shape[1]} columns")
    return {name: data[:, i] for i, name in enumerate(header)}


def _plain_numbers(values: Sequence[Any]) -> bool:
    """Whether every item is a finite float or an int (of exactly those types: no bool, no numpy)."""
    if not all(type(v) is float or type(v) is int for v in values):
        return False
    try:
        return all(map(math.isfinite, values))
    except OverflowError:  # an int too large for a float: finite, but left to the item by item path
        return False


def jsonable(value: Any) -> Any:
    """Convert numpy scalars and arrays to JSON types; non-finite floats become None."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        # A list of plain finite floats and ints (a blend arc; a program's summary holds tens of
        # thousands) comes out as it is: the same list the loop below makes, without a call per item.
        if _plain_numbers(value):
            return list(value)
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else None
    return value


def write_json(path: Path | str, data: Mapping[str, Any]) -> None:
    """Write ``data`` as indented JSON, strict (no NaN)."""
    value = jsonable(data)
    try:
        text = _indented_json(value)
    except _NotPlain:
        text = json.dumps(value, indent=2, allow_nan=False)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
        f.write("\n")


class _NotPlain(Exception):
    """A value _indented_json leaves to the json module (a non-finite float, a key that is no string, ...)."""


_json_str = json.encoder.encode_basestring_ascii
_SCALARS = (str, int, float, type(None))


def _json_scalar(v: Any) -> str:
    # In json.encoder's order (bool before int); its C string encoder, int and float repr.
    if isinstance(v, str):
        return _json_str(v)
    if v is None:
        return "null"
    if v is True:
        return "true"
    if v is False:
        return "false"
    if isinstance(v, int):
        return int.__repr__(v)
    if isinstance(v, float) and math.isfinite(v):
        return float.__repr__(v)
    raise _NotPlain


def _indented_json(value: Any) -> str:
    """``json.dumps(value, indent=2, allow_nan=False)``, the same text: the json module writes an
    indented document in pure Python, item by item (a program's summary.json with its blend arcs
    took it seconds); here a list of scalars is one join. _NotPlain for anything else than str keys
    and str, int, float, bool, None, list, tuple and dict values."""
    out: List[str] = []

    def emit(v: Any, nl: str) -> None:
        if isinstance(v, (list, tuple)):
            if not v:
                out.append("[]")
                return
            inner = nl + "  "
            if _plain_numbers(v):  # repr is int's and float's own, as json writes them
                out.append("[" + inner + ("," + inner).join(map(repr, v)) + nl + "]")
                return
            if all(isinstance(x, _SCALARS) for x in v):
                out.append("[" + inner + ("," + inner).join(map(_json_scalar, v)) + nl + "]")
                return
            sep = "[" + inner
            for x in v:
                out.append(sep)
                emit(x, inner)
                sep = "," + inner
            out.append(nl + "]")
        elif isinstance(v, dict):
            if not v:
                out.append("{}")
                return
            inner = nl + "  "
            sep = "{" + inner
            for k, x in v.items():
                if not isinstance(k, str):
                    raise _NotPlain
                out.append(sep + _json_str(k) + ": ")
                emit(x, inner)
                sep = "," + inner
            out.append(nl + "}")
        else:
            out.append(_json_scalar(v))

    emit(value, "\n")
    return "".join(out)


def read_json(path: Path | str, max_bytes: int = MAX_PLAN_BYTES) -> Any:
    """Read a JSON file (ValueError when malformed or nested too deeply, InputError when not a
    regular file or larger than ``max_bytes``)."""
    text = read_input_bytes(path, "JSON file", max_bytes).decode("utf-8")
    try:
        return json.loads(text)
    except RecursionError:
        raise ValueError("nested too deeply") from None


def read_plan_summary(plan_dir: Path | str) -> Tuple[Any, Path]:
    """A plan folder's summary.json as parsed, and the path of its trajectory.csv (not read); a
    folder without both files, or a summary that is not JSON, is an InputError naming the file."""
    plan_dir = Path(plan_dir)
    summary_path, traj_path = plan_dir / "summary.json", plan_dir / "trajectory.csv"
    for p in (summary_path, traj_path):
        if not p.is_file():
            raise InputError(f"{p}: not found (is {plan_dir} a plan folder?)")
    try:
        return read_json(summary_path), traj_path
    except (ValueError, UnicodeDecodeError) as e:
        raise InputError(f"{summary_path}: not valid JSON: {e}") from None


def read_plan(plan_dir: Path | str) -> Tuple[Any, Dict[str, np.ndarray]]:
    """Read a plan folder back: (summary.json as parsed, trajectory.csv as columns).

    Every way a folder can fail to be a plan is an InputError naming the file.
    """
    summary, traj_path = read_plan_summary(plan_dir)
    try:
        columns = read_csv(traj_path)
    except (ValueError, UnicodeDecodeError, UserWarning) as e:
        raise InputError(f"{traj_path}: not a servotraj trajectory: {e}") from None
    return summary, columns
