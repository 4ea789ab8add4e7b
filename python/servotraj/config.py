"""Validated settings: the one place that knows every key, its unit and its default.

A planner declares a :class:`Schema` of tables of :class:`Key`. :meth:`Schema.load` merges, in
order, the defaults, a TOML file and command-line overrides, and refuses anything it does not
know or cannot accept with an :class:`~servotraj.errors.InputError` that names the key.
"""
from __future__ import annotations

import argparse
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib  # type: ignore[no-redef]

from .errors import InputError

__all__ = ["Key", "Schema", "Settings", "read_toml"]

Settings = Dict[str, Dict[str, Any]]

_MAX_INT = 2 ** 53  # largest magnitude of an "int" key
# A number on the command line: ASCII digits, optional sign, point and exponent; no "_" separators,
# no full-width digits (Python's float() takes both). inf and nan are read so as to be refused by name.
_FLOAT_TEXT = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|[+-]?(?:inf|infinity|nan)",
                         re.IGNORECASE | re.ASCII)
_INT_TEXT = re.compile(r"[+-]?\d+", re.ASCII)
#: Largest config file read (bytes).
MAX_CONFIG_BYTES = 1 << 20


@dataclass(frozen=True)
class Key:
    """One setting: its TOML name, kind, default, unit and bounds."""

    name: str  #: TOML key name
    kind: str  #: one of float, int, bool, str, vec2, floats, range2 ([[xmin, xmax], [ymin, ymax]])
    default: Any  #: value when neither the file nor a flag sets it (None: required or unset)
    unit: str = ""  #: physical unit, shown in help and in docs/reference.md
    help: str = ""  #: one-line description
    positive: bool = False  #: numbers must be finite and > 0
    nonnegative: bool = False  #: numbers must be finite and >= 0
    minimum: Optional[float] = None  #: inclusive lower bound
    maximum: Optional[float] = None  #: inclusive upper bound
    choices: Optional[Tuple[Any, ...]] = None  #: allowed values
    flag: Optional[str] = None  #: command-line flag that overrides it, e.g. "--amax"
    length: Optional[int] = None  #: for kind "floats", the required number of elements
    check: Optional[Callable[[Any], Optional[str]]] = None  #: extra check, returns a complaint
    path: bool = False  #: a file path (a bare name such as "s" is not): in a TOML file, relative to its folder

    def where(self, table: str) -> str:
        """The key as a user would write it, with its table."""
        return f"[{table}] {self.name}" if table else self.name

    def coerce(self, table: str, value: Any, text: bool = False) -> Any:
        """Validate ``value`` for this key and return it in canonical form. ``text``: the value is
        command-line text, so a number may be written as a string; in a file it must not be."""
        where = self.where(table)
        kind = self.kind
        if value is None:
            return None
        if kind == "bool":
            if not isinstance(value, bool):
                raise InputError(f"{where}: expected true or false, got {value!r}")
            return value
        if kind == "str":
            if not isinstance(value, str):
                raise InputError(f"{where}: expected a string, got {value!r}")
            out: Any = value
        elif kind in ("float", "int"):
            out = self._number(where, value, text=text)
        elif kind in ("vec2", "floats"):
            if isinstance(value, str):
                if not text:
                    raise InputError(f"{where}: expected a list of numbers, got {value!r}, a string")
                parts = [p for p in value.replace(",", " ").split() if p]
                value = parts
            if not isinstance(value, (list, tuple)):
                raise InputError(f"{where}: expected a list of numbers, got {value!r}")
            need = 2 if kind == "vec2" else self.length
            if need is not None and len(value) != need:
                raise InputError(f"{where}: expected {need} numbers, got {len(value)}")
            if len(value) == 0:
                raise InputError(f"{where}: expected at least one number")
            out = [self._number(where, v, as_float=True, text=text) for v in value]
        elif kind == "range2":
            shape = "expected [[xmin, xmax], [ymin, ymax]]"
            if not (isinstance(value, (list, tuple)) and len(value) == 2
                    and all(isinstance(r, (list, tuple)) and len(r) == 2 for r in value)):
                raise InputError(f"{where}: {shape}, got {value!r}")
            out = [[self._number(where, v, as_float=True, text=text) for v in r] for r in value]
            if any(lo > hi for lo, hi in out):
                raise InputError(f"{where}: {shape} with min <= max, got {value!r}")
        else:  # pragma: no cover - a programming error in a schema
            raise ValueError(f"unknown kind {kind!r} for {where}")
        if self.choices is not None and out not in self.choices:
            allowed = ", ".join(str(c) for c in self.choices)
            raise InputError(f"{where}: must be one of {allowed}, got {value!r}")
        if self.check is not None:
            complaint = self.check(out)
            if complaint:
                raise InputError(f"{where}: {complaint}")
        return out

    def _number(self, where: str, value: Any, as_float: bool = False, text: bool = False) -> Any:
        if isinstance(value, bool):
            raise InputError(f"{where}: expected a number, got {value!r}")
        if isinstance(value, str):
            value = self._parse_text(where, value, as_float, text)
        if not isinstance(value, (int, float)):
            raise InputError(f"{where}: expected a number, got {value!r}")
        if self.kind == "int" and not as_float:
            if isinstance(value, float):
                if not math.isfinite(value):
                    raise InputError(f"{where}: must be finite, got {value!r}")
                if not value.is_integer():
                    raise InputError(f"{where}: expected a whole number, got {value!r}")
                value = int(value)
            # Whole numbers go to C++ as 64-bit integers; beyond 2^53 a float would not even be exact.
            if abs(value) > _MAX_INT:
                raise InputError(f"{where}: must be at most {_MAX_INT:.3g} in magnitude, got {value!r}")
        else:
            value = float(value)
        if isinstance(value, float) and not math.isfinite(value):
            raise InputError(f"{where}: must be finite, got {value!r}")
        if self.positive and not value > 0:
            raise InputError(f"{where}: must be > 0, got {value!r}")
        if self.nonnegative and not value >= 0:
            raise InputError(f"{where}: must be >= 0, got {value!r}")
        if self.minimum is not None and value < self.minimum:
            raise InputError(f"{where}: must be >= {self.minimum:g}, got {value!r}")
        if self.maximum is not None and value > self.maximum:
            raise InputError(f"{where}: must be <= {self.maximum:g}, got {value!r}")
        return value


    def _parse_text(self, where: str, value: str, as_float: bool, text: bool) -> Any:
        """A number written as text: only on the command line, and only in plain ASCII notation."""
        if not text:
            raise InputError(f"{where}: expected a number, got {value!r}, a string (write numbers without quotes)")
        stripped = value.strip()
        if as_float or self.kind == "float":
            if not _FLOAT_TEXT.fullmatch(stripped):
                raise InputError(f"{where}: expected a number, got {value!r}")
            return float(stripped)
        if not _INT_TEXT.fullmatch(stripped):
            if _FLOAT_TEXT.fullmatch(stripped):
                raise InputError(f"{where}: expected a whole number, got {value!r}")
            raise InputError(f"{where}: expected a number, got {value!r}")
        return int(stripped)


def read_toml(path: Path | str) -> Dict[str, Any]:
    """Parse a TOML file; malformed or unreadable files raise InputError naming the file."""
    from .io import read_input_bytes

    path = Path(path)
    raw = read_input_bytes(path, "config", MAX_CONFIG_BYTES)
    try:
        return tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise InputError(f"{path}: malformed TOML: not UTF-8 text") from None
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"{path}: malformed TOML: {e}") from None
    except RecursionError:
        raise InputError(f"{path}: malformed TOML: nested too deeply") from None


def resolve_path(value: str, base: Path) -> str:
    """``value`` made relative to folder ``base`` when it is a relative file path (it has a folder
    part or a file ending); a bare name such as "s" or "circle" is left as it is."""
    p = Path(value)
    if p.is_absolute() or not (p.suffix or os.sep in value or "/" in value):
        return value
    return str(base / p)


class Schema:
    """Tables of keys for one command. The table "" holds top-level keys."""

    def __init__(self, tables: Mapping[str, Sequence[Key]]):
        self.tables: Dict[str, Dict[str, Key]] = {t: {k.name: k for k in keys} for t, keys in tables.items()}

    def keys(self) -> Iterable[Tuple[str, Key]]:
        """Every (table, key) pair, in declaration order."""
        for table, keys in self.tables.items():
            for key in keys.values():
                yield table, key

    def defaults(self) -> Settings:
        """The settings when nothing is given."""
        return {t: {k.name: k.default for k in keys.values()} for t, keys in self.tables.items()}

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        """Add ``--config`` and one flag per key that declares one."""
        parser.add_argument("--config", metavar="FILE.toml", help="TOML file with settings (flags override it)")
        for table, key in self.keys():
            if key.flag is None:
                continue
            unit = f" [{key.unit}]" if key.unit else ""
            default = "" if key.default is None else f" (default {key.default})"
            dest = _dest(table, key)
            if key.kind == "bool":
                parser.add_argument(key.flag, dest=dest, action=argparse.BooleanOptionalAction, default=None,
                                    help=f"{key.help}{default}")
            else:
                parser.add_argument(key.flag, dest=dest, default=None, metavar=key.name.upper(),
                                    help=f"{key.help}{unit}{default}")

    def load(self, path: Optional[Path | str] = None, args: Optional[argparse.Namespace] = None,
             overrides: Optional[Mapping[str, Mapping[str, Any]]] = None) -> Settings:
        """Defaults, then the TOML file at ``path``, then ``overrides``, then flags in ``args``."""
        settings = self.defaults()
        layers: List[Tuple[str, Mapping[str, Any], Optional[Path]]] = []
        if path is not None:
            layers.append((str(path), read_toml(path), Path(path).absolute().parent))
        if overrides:
            layers.append(("overrides", overrides, None))
        for source, data, base in layers:
            self._merge(settings, data, source, base)
        if args is not None:
            for table, key in self.keys():
                if key.flag is None:
                    continue
                value = getattr(args, _dest(table, key), None)
                if value is not None:
                    settings[table][key.name] = self._coerce_flag(table, key, value)
        return settings

    def _coerce_flag(self, table: str, key: Key, value: Any) -> Any:
        try:
            return key.coerce(table, value, text=True)
        except InputError as e:
            raise InputError(f"{key.flag}: {str(e).split(': ', 1)[1]}") from None

    def _merge(self, settings: Settings, data: Mapping[str, Any], source: str, base: Optional[Path] = None) -> None:
        for name, value in data.items():
            if name in self.tables and isinstance(value, Mapping):
                table = name
                for key_name, v in value.items():
                    key = self.tables[table].get(key_name)
                    if key is None:
                        raise InputError(f"{source}: unknown key [{table}] {key_name}{self._hint(table)}")
                    settings[table][key_name] = self._coerce_in(source, table, key, v, base)
            elif "" in self.tables and name in self.tables[""]:
                settings[""][name] = self._coerce_in(source, "", self.tables[""][name], value, base)
            else:
                kind = "table" if isinstance(value, Mapping) else "key"
                raise InputError(f"{source}: unknown {kind} {name}{self._hint(None)}")

    @staticmethod
    def _coerce_in(source: str, table: str, key: Key, value: Any, base: Optional[Path] = None) -> Any:
        try:
            out = key.coerce(table, value)
        except InputError as e:
            raise InputError(f"{source}: {e}") from None
        if key.path and base is not None and isinstance(out, str):
            out = resolve_path(out, base)
        return out

    def _hint(self, table: Optional[str]) -> str:
        if table is None:
            names = [f"[{t}]" for t in self.tables if t] + list(self.tables.get("", {}))
        else:
            names = list(self.tables[table])
        return f" (known: {', '.join(names)})" if names else ""


def _dest(table: str, key: Key) -> str:
    return f"cfg__{table}__{key.name}"
