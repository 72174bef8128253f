"""Kinematic tracking control of section 6 (ERRATA-corrected), simulation and study metrics.

Public names: references (:class:`ReferenceSample`, :class:`CircleReference`,
:class:`BipedHipReference`, :class:`SetPoint`, :class:`OscillationReference`,
:class:`OutAndBackReference`, :class:`CallableReference`, :func:`transformed`,
:func:`in_base_frame`), pseudo-inverses (:class:`DampedPinv`, :class:`PlainPinv`), the law
(:class:`TaskLaw`, :class:`Task`), the controller (:class:`TrackingController`,
:class:`ControlOutput`), :func:`simulate` / :class:`SimulationResult`, the biped runner
(:func:`simulate_biped`, :class:`Leg`, :class:`BipedResult`), :func:`metrics` and
:func:`task_metrics`. Tasks as objects, their combiner and controller:
:mod:`cgactl.control.tasks`. The compiled step and loop: :mod:`cgactl.control.compiled`
(:func:`use_path` picks ``"auto"`` or ``"python"``).
"""

from cgactl.control.biped import BipedResult, Leg, simulate_biped
from cgactl.control.compiled import outputs as _outputs  # noqa: F401  # sets the compiled step
from cgactl.control.compiled.path import use_path
from cgactl.control.controller import (
    Controller,
    ControlOutput,
    KinematicsProvider,
    TrackingController,
)
from cgactl.control.dls import DampedPinv, PinvResult, PlainPinv, manipulability
from cgactl.control.law import SolveInfo, Task, TaskLaw
from cgactl.control.metrics import biped_metrics, fit_decay_rate, metrics
from cgactl.control.references import (
    BipedHipReference,
    CallableReference,
    CircleReference,
    OscillationReference,
    OutAndBackReference,
    Reference,
    ReferenceSample,
    SetPoint,
    TransformedReference,
    in_base_frame,
    transformed,
)
from cgactl.control.simulate import SimulationResult, simulate
from cgactl.control.task_metrics import task_metrics

__all__ = [
    "BipedHipReference",
    "BipedResult",
    "CallableReference",
    "CircleReference",
    "ControlOutput",
    "Controller",
    "DampedPinv",
    "KinematicsProvider",
    "Leg",
    "OscillationReference",
    "OutAndBackReference",
    "PinvResult",
    "PlainPinv",
    "Reference",
    "ReferenceSample",
    "SetPoint",
    "SimulationResult",
    "SolveInfo",
    "Task",
    "TaskLaw",
    "TrackingController",
    "TransformedReference",
    "biped_metrics",
    "fit_decay_rate",
    "in_base_frame",
    "manipulability",
    "metrics",
    "simulate",
    "simulate_biped",
    "task_metrics",
    "transformed",
    "use_path",
]
