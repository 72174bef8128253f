"""Exception hierarchy of cgactl.

Every error raised on purpose by cgactl derives from :class:`CgaError`; so do the errors of
the study side, which live where they are raised (``baselines.errors``: a failed QP, a start
outside the joint limits; ``studies.errors``: a malformed study file, an unreachable
reference). Each subclass carries the data that explains what went
wrong as attributes, so calling code can react without parsing messages.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any


def _rebuilt(cls: type[CgaError], args: tuple[Any, ...], state: dict[str, Any]) -> CgaError:
    """An error of class ``cls`` with the message ``args`` and the attributes ``state``, built
    without calling its ``__init__`` (whose arguments differ from class to class)."""
    error = cls.__new__(cls)
    Exception.__init__(error, *args)
    error.__dict__.update(state)
    return error


class CgaError(Exception):
    """Root of every exception raised on purpose by cgactl.

    Every subclass pickles with its message and attributes, whatever its ``__init__`` takes, so
    an error raised in a worker process (the study runner's pool, a Dask worker) reaches the
    parent as itself instead of breaking the pool."""

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuilt, (type(self), self.args, dict(self.__dict__)))


class InvalidInputError(CgaError, ValueError):
    """An argument has the wrong shape, type or value."""


class ShapeError(InvalidInputError):
    """An array argument has the wrong shape.

    Attributes: ``name`` of the argument, ``expected`` shape description, ``got`` shape.
    """

    def __init__(self, name: str, expected: str, got: tuple[int, ...] | str) -> None:
        self.name = name
        self.expected = expected
        self.got = got
        super().__init__(f"{name} must have shape {expected}, got {got}")


class NonFiniteError(InvalidInputError):
    """An argument contains NaN or infinity.

    Attributes: ``name`` of the argument, ``index`` of the first bad entry (or None).
    """

    def __init__(self, name: str, index: Any = None, detail: str = "") -> None:
        self.name = name
        self.index = index
        where = f" at index {index}" if index is not None else ""
        extra = f" ({detail})" if detail else ""
        super().__init__(f"{name} contains NaN or inf{where}{extra}")


class DegenerateGeometryError(CgaError, ValueError):
    """A construction has no unique answer (coplanar points for a sphere, a zero direction...).

    Attributes: ``what`` was being built and ``reason``.
    """

    def __init__(self, what: str, reason: str) -> None:
        self.what = what
        self.reason = reason
        super().__init__(f"cannot build {what}: {reason}")


class NotInvertibleError(CgaError, ArithmeticError):
    """A multivector has no inverse (for example a null vector)."""


class UnknownBladeError(InvalidInputError, KeyError):
    """A blade name such as ``"e17"`` is not a basis blade of G(4,1)."""

    def __init__(self, name: str) -> None:
        self.blade = name
        super().__init__(
            f"unknown blade {name!r}: use '1' or '' for the scalar, or e<indices> with "
            "distinct indices from 1..5 such as 'e12' or 'e145'"
        )

    def __str__(self) -> str:  # KeyError would otherwise repr() the message
        return str(self.args[0])


class FrameNotFoundError(InvalidInputError, KeyError):
    """A frame name is not in the robot model, or names several frames.

    Attributes: ``frame`` asked for, ``valid`` names (sorted), ``frame_type`` asked for (or
    None) and ``candidates``: ``(name, type)`` of the frames that carry that name when it is
    ambiguous (types ``body``, ``joint``, ``fixed``, ``op``, ``sensor``), else empty.
    """

    def __init__(
        self,
        frame: str,
        valid: Sequence[str],
        *,
        frame_type: str | None = None,
        candidates: Sequence[tuple[str, str]] = (),
    ) -> None:
        self.frame = frame
        self.valid = sorted(valid)
        self.frame_type = frame_type
        self.candidates = list(candidates)
        if self.candidates and frame_type is None:
            listed = ", ".join(f"{name} ({kind})" for name, kind in self.candidates)
            message = (
                f"frame {frame!r} is ambiguous: {len(self.candidates)} frames carry that name "
                f"({listed}); give its type as well, e.g. {{ name = {frame!r}, type = "
                f"{self.candidates[0][1]!r} }} (cgactl check: --tip-type / --base-type)"
            )
        elif self.candidates:
            listed = ", ".join(f"{name} ({kind})" for name, kind in self.candidates)
            message = (
                f"no frame {frame!r} of type {frame_type!r} in the model; frames with that "
                f"name: {listed}"
            )
        else:
            message = f"frame {frame!r} not in the model; valid frames: {', '.join(self.valid)}"
        super().__init__(message)

    def __str__(self) -> str:
        return str(self.args[0])


class UnsupportedJointError(InvalidInputError):
    """A joint in the kinematic chain is of a type the CGA chain cannot represent.

    Attributes: ``joint`` name and ``joint_type`` (e.g. ``"JointModelFreeFlyer"``).
    """

    def __init__(self, joint: str, joint_type: str, supported: str = "", hint: str = "") -> None:
        self.joint = joint
        self.joint_type = joint_type
        extra = f"; supported: {supported}" if supported else ""
        extra += f"; {hint}" if hint else ""
        super().__init__(f"joint {joint!r} has unsupported type {joint_type}{extra}")


class FreeFlyerRootError(UnsupportedJointError):
    """A chain would run through a free-flyer (floating-base) joint.

    Attributes: ``joint``, ``joint_type`` and ``root_body``: the body the free flyer carries
    (the trunk or pelvis), the natural base of a chain.
    """

    def __init__(self, joint: str, joint_type: str, root_body: str) -> None:
        self.root_body = root_body
        super().__init__(
            joint,
            joint_type,
            hint=(
                f"a chain cannot run through a floating base: use base = {root_body!r} "
                "(the root body) or lock the root joint"
            ),
        )


class MimicLeaderError(UnsupportedJointError):
    """A mimic joint on the chain follows a joint whose coordinate the chain cannot own.

    Attributes: ``joint`` (the mimicking joint), ``leader`` and ``reason``.
    """

    def __init__(self, joint: str, leader: str, reason: str) -> None:
        self.leader = leader
        self.reason = reason
        super().__init__(joint, "JointModelMimic", hint=f"it mimics {leader!r}: {reason}")


class ModelLoadError(InvalidInputError):
    """A robot description (URDF, SRDF) cannot be read or parsed.

    Attributes: ``path`` of the file and ``reason``.
    """

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"cannot load {path}: {reason}")


class UnknownNameError(InvalidInputError, KeyError):
    """A name (robot, method, mode, solver, reference...) is not one of the valid choices.

    Attributes: ``kind`` of name, ``name`` given, ``valid`` choices.
    """

    def __init__(self, kind: str, name: str, valid: Sequence[str]) -> None:
        self.kind = kind
        self.name = name
        self.valid = sorted(valid)
        super().__init__(f"unknown {kind} {name!r}; valid choices: {', '.join(self.valid)}")

    def __str__(self) -> str:
        return str(self.args[0])


class SolverError(CgaError, RuntimeError):
    """A numerical solver failed.

    Attributes: ``solver`` name, ``status`` it reported, ``problem`` (the data it was given).
    """

    def __init__(self, solver: str, status: str, problem: Any = None, detail: str = "") -> None:
        self.solver = solver
        self.status = status
        self.problem = problem
        extra = f": {detail}" if detail else ""
        super().__init__(f"solver {solver} failed with status {status!r}{extra}")


class SimulationError(CgaError, RuntimeError):
    """A closed-loop run had to stop.

    Attributes: ``step`` index, ``t`` time [s], ``reason``.
    """

    def __init__(self, step: int, t: float, reason: str) -> None:
        self.step = step
        self.t = t
        self.reason = reason
        super().__init__(f"simulation stopped at step {step} (t = {t:.6g} s): {reason}")
