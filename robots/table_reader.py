"""Typed, validated access to the tables of a TOML file (robot descriptions, study files).

Every problem is an error of :attr:`TableReader.error_type` (``RobotSpecError`` here,
``StudySpecError`` for study files: :mod:`studies.toml_reader`) naming the file, the dotted
key and, where there is a fixed set, the valid choices.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar

from cgactl.robots.errors import RobotSpecError, TableError

Number = float | tuple[float, ...]


class TableReader:
    """Typed access to a TOML table that raises :attr:`error_type` with file and key."""

    #: The error raised, called as ``error_type(file, key, reason, choices)``.
    error_type: ClassVar[type[Exception]] = RobotSpecError

    def __init__(self, file: str, table: Mapping[str, Any], prefix: str, allowed: Sequence[str]):
        self.file, self.table, self.prefix = file, table, prefix
        if not isinstance(table, Mapping):
            raise self.error_type(
                file, prefix or None, f"must be a table, got {type_name(table)}", None
            )
        for key in table:
            if key not in allowed:
                raise self.error_type(file, self.key(key), "unknown key", allowed)

    def key(self, key: str) -> str:
        return f"{self.prefix}.{key}" if self.prefix else key

    def error(self, key: str, reason: str, choices: Sequence[str] | None = None) -> Exception:
        return self.error_type(self.file, self.key(key), reason, choices)

    def has(self, key: str) -> bool:
        return key in self.table

    def string(self, key: str, default: str | None = None, choices: Sequence[str] = ()) -> str:
        value = self.table.get(key, default)
        if value is None:
            raise self.error(key, "is required", choices or None)
        if not isinstance(value, str):
            raise self.error(key, f"must be a string, got {type_name(value)}", choices or None)
        if choices and value not in choices:
            raise self.error(key, f"unknown value {value!r}", choices)
        return value

    def number(self, key: str, default: float | None = None, positive: bool = False) -> float:
        value = self.table.get(key, default)
        if value is None:
            raise self.error(key, "is required")
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(key, f"must be a number, got {type_name(value)}")
        if not math.isfinite(value):
            raise self.error(key, f"must be a finite number, got {value}")
        if positive and not value > 0:
            raise self.error(key, f"must be > 0, got {value}")
        return float(value)

    def boolean(self, key: str, default: bool) -> bool:
        value = self.table.get(key, default)
        if not isinstance(value, bool):
            raise self.error(key, f"must be true or false, got {type_name(value)}")
        return value

    def vector(self, key: str, sizes: Sequence[int], default: Any = None) -> tuple[float, ...]:
        value = self.table.get(key, default)
        if value is None:
            raise self.error(key, "is required")
        ok = isinstance(value, list) and all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in value
        )
        if ok and not all(math.isfinite(v) for v in value):
            raise self.error(key, f"must hold finite numbers, got {value!r}")
        if not ok or len(value) not in sizes:
            want = " or ".join(str(s) for s in sizes)
            raise self.error(key, f"must be a list of {want} numbers, got {value!r}")
        return tuple(float(v) for v in value)

    def gain(self, key: str, default: float, sizes: Sequence[int]) -> Number:
        value = self.table.get(key, default)
        if isinstance(value, list):
            vec = self.vector(key, sizes)
            if min(vec) <= 0:
                raise self.error(key, f"gains must be > 0 (ERRATA: stable for k > 0), got {vec}")
            return vec
        return self.number(key, default, positive=True)


def read_toml(path: str | Path, error_type: type[TableError] = RobotSpecError) -> dict[str, Any]:
    """The parsed TOML document at ``path`` (``error_type`` naming the file if it cannot be
    read or is not valid TOML)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise error_type(str(path), None, f"cannot read the file ({exc.strerror})") from exc
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error_type(str(path), None, f"not valid TOML: {exc}") from exc


def type_name(value: Any) -> str:
    return {str: "string", bool: "boolean", int: "integer", float: "number", list: "list",
            dict: "table"}.get(type(value), type(value).__name__)  # fmt: skip
