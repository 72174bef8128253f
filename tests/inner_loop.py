"""The shipped studies the inner loop (``make test-fast``) runs of a test parametrized over
every shipped study: one arm circle, the singularity study and two task studies (inequality and
primitive). The other studies' cases carry the ``slow`` mark, so ``make test`` runs them all."""

from __future__ import annotations

from typing import Any

import pytest

INNER_LOOP_STUDIES = ("ur5_circle", "singularity", "ur5_keep_out", "ur5_pen_on_plane")


def inner_loop(params: list[Any]) -> list[Any]:
    """``params`` (ids ``study/case``) with the slow mark on every study not in
    :data:`INNER_LOOP_STUDIES`."""
    return [
        p if p.id.split("/")[0] in INNER_LOOP_STUDIES
        else pytest.param(*p.values, id=p.id, marks=(*p.marks, pytest.mark.slow))
        for p in params
    ]  # fmt: skip
