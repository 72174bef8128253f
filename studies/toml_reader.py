"""Typed, validated access to the tables of a study TOML file: :class:`TableReader` raising
:class:`studies.errors.StudySpecError` (file, dotted key, valid choices)."""

from __future__ import annotations

from cgactl.robots.table_reader import TableReader as _Reader
from cgactl.robots.table_reader import read_toml, type_name
from cgactl.studies.errors import StudySpecError

__all__ = ["TableReader", "read_toml", "type_name"]


class TableReader(_Reader):
    """:class:`robots.table_reader.TableReader` for study files (errors: StudySpecError)."""

    error_type = StudySpecError
