"""Every CgaError pickles with its message and attributes, whatever its ``__init__`` takes: an
error raised in a worker process (the study runner's pool) reaches the parent as itself."""

from __future__ import annotations

import inspect
import pickle
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np
import pytest

import cgactl.baselines.errors
import cgactl.robots.errors
import cgactl.studies.errors
from cgactl.baselines.errors import MissingDependencyError
from cgactl.errors import CgaError, ShapeError, SimulationError, UnknownNameError

MODULES = (cgactl.errors, cgactl.baselines.errors, cgactl.robots.errors, cgactl.studies.errors)


def _subclasses(cls: type[CgaError]) -> list[type[CgaError]]:
    found = []
    for sub in cls.__subclasses__():
        found += [sub, *_subclasses(sub)]
    return found


def _same(a: BaseException, b: BaseException) -> None:
    assert type(a) is type(b) and str(a) == str(b) and a.args == b.args
    assert a.__dict__.keys() == b.__dict__.keys()
    for key, value in a.__dict__.items():
        other = b.__dict__[key]
        if isinstance(value, np.ndarray):
            np.testing.assert_array_equal(value, other)
        else:
            assert other == value, key


@pytest.mark.parametrize(
    "error",
    [
        MissingDependencyError("trac_ik", "pytracik", "ik-peers"),
        ShapeError("q", "(6,)", (7,)),
        UnknownNameError("robot", "ur6", ["ur5", "ur10"]),
        SimulationError(41, 0.041, "q is not finite"),
    ],
    ids=lambda e: type(e).__name__,
)
def test_an_error_survives_pickling_with_its_attributes(error: CgaError) -> None:
    _same(error, pickle.loads(pickle.dumps(error)))


def _with_text_arguments(cls: type[CgaError]) -> CgaError | None:
    """An instance made with a short text for each required argument, or None when the
    class's ``__init__`` does not accept text there (it is covered by the explicit cases)."""
    params = list(inspect.signature(cls.__init__).parameters.values())[1:]
    args: list[Any] = [
        f"{p.name}-value"
        for p in params
        if p.default is inspect.Parameter.empty and p.kind is p.POSITIONAL_OR_KEYWORD
    ]
    try:
        return cls(*args)
    except Exception:
        return None


def test_every_error_class_of_the_project_pickles() -> None:
    classes = sorted(
        {c for c in _subclasses(CgaError) if c.__module__.startswith("cgactl")},
        key=lambda c: c.__qualname__,
    )
    built = [e for e in map(_with_text_arguments, classes) if e is not None]
    assert len(classes) >= 29 and len(built) >= 0.8 * len(classes), (len(classes), len(built))
    for error in built:
        _same(error, pickle.loads(pickle.dumps(error)))


def _raise_missing(_: int) -> None:
    raise MissingDependencyError("pink", "pin-pink", "bench")


def test_an_error_raised_in_a_worker_process_reaches_the_parent_as_itself() -> None:
    with ProcessPoolExecutor(1) as pool, pytest.raises(MissingDependencyError) as caught:
        pool.submit(_raise_missing, 0).result()
    assert caught.value.extra == "bench" and caught.value.package == "pin-pink"
