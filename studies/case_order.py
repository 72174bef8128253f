"""The order in which a pool computes a run's cases: spread over the compiled kernels they need.

On a cold numba cache the first case of each kind compiles its kernels (up to a minute or two
each on this project's 2-core reference machine). Submitted in study order, a pool's workers
start on cases of the same method and compile the same kernels twice, side by side; spread,
they compile different ones. A case's result does not depend on when or where it runs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from cgactl.errors import InvalidInputError
from cgactl.studies.spec import CaseSpec

PendingCase = tuple[CaseSpec, Path, Any]


def compile_family(case: CaseSpec) -> tuple[str, str, bool]:
    """What decides which compiled kernels a case needs: its method kind, its kinematics
    provider and whether its study runs task lists."""
    try:
        kinematics = str(case.method.option("kinematics"))
    except InvalidInputError:  # a kind without a choice of provider
        kinematics = ""
    return case.method.kind, kinematics, case.study.uses_tasks


def spread_families(todo: list[PendingCase]) -> list[PendingCase]:
    """``todo`` reordered so that consecutive cases come from different :func:`compile_family`
    groups in turn (each group's cases keep their order): on a cold numba cache the workers'
    first cases then compile different kernels side by side instead of the same ones twice.
    A case's result does not depend on when it runs."""
    groups: dict[tuple[str, str, bool], list[PendingCase]] = {}
    for item in todo:
        groups.setdefault(compile_family(item[0]), []).append(item)
    queues = list(groups.values())
    spread: list[PendingCase] = []
    while queues:
        spread += [queue.pop(0) for queue in queues]
        queues = [queue for queue in queues if queue]
    return spread
