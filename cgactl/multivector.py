"""The ``Multivector`` value type of G(4,1).

Coefficients are held in the e1..e5 blade basis (see :mod:`cgactl.basis`), either as a float64
array of 32 numbers or as an object array of symbols (casadi ``SX``/``MX``) for automatic
differentiation. Operators:

- ``A * B`` geometric product, ``A ^ B`` outer product, ``A | B`` Hestenes inner product
  ``<A_r B_s>_{|r-s|}`` (zero when either factor is a scalar), ``A << B`` left contraction
  ``A ⌋ B``, ``A >> B`` right contraction ``A ⌊ B``, ``~A`` reversion (eq. 15).
- ``A.commutator(B)`` = ½(AB - BA) (eq. 2), ``A.dual()`` = A I⁻¹ (I = e12345, I² = -1).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any, Union

import numpy as np
from numpy.typing import NDArray

from cgactl import kernels
from cgactl.basis import (
    BLADE_NAMES,
    CONJUGATE_SIGNS,
    GRADES,
    INVOLUTION_SIGNS,
    N_BLADES,
    REVERSE_SIGNS,
    blade_index,
)
from cgactl.errors import InvalidInputError, NonFiniteError, NotInvertibleError, ShapeError
from cgactl.scalars import check_finite_scalar, is_scalar_like, is_symbol, scale, times

FloatArray = NDArray[np.float64]
Operand = Union["Multivector", int, float, np.floating[Any]]

DEFAULT_ATOL = 1e-12
_F64 = np.dtype(np.float64)


class Multivector:
    """A multivector of G(4,1): 32 coefficients on the blades 1, e1, ..., e12345."""

    __slots__ = ("coefficients",)
    # numpy scalars and casadi symbols (SX.__array_priority__ = 1001) defer to our operators
    __array_priority__ = 10_000
    __hash__ = None  # type: ignore[assignment]  # equality is approximate

    coefficients: NDArray[Any]

    def __init__(self, coefficients: Iterable[Any] | NDArray[Any]) -> None:
        arr = np.asarray(coefficients)
        if arr.shape != (N_BLADES,):
            raise ShapeError("coefficients", "(32,)", tuple(arr.shape))
        if arr.dtype != object:
            arr = arr.astype(np.float64, copy=True)
            bad = np.flatnonzero(~np.isfinite(arr))
            if bad.size:
                raise NonFiniteError("coefficients", int(bad[0]), BLADE_NAMES[int(bad[0])])
        else:
            arr = arr.copy()
        self.coefficients = arr

    @classmethod
    def wrap(cls, arr: NDArray[Any]) -> Multivector:
        """Wrap a (32,) coefficient array the caller built and owns (no copy, no validation:
        for the library's own kernels)."""
        obj = object.__new__(cls)
        obj.coefficients = arr
        return obj

    # ----------------------------------------------------------------- construction
    @classmethod
    def zero(cls) -> Multivector:
        return cls.wrap(np.zeros(N_BLADES))

    @classmethod
    def scalar(cls, value: Any) -> Multivector:
        arr = np.zeros(N_BLADES, dtype=object if is_symbol(value) else np.float64)
        arr[0] = value
        return cls(arr)

    @classmethod
    def from_blades(cls, blades: Mapping[str, Any]) -> Multivector:
        """Build from ``{"e12": 1.0, "1": 0.5, ...}`` (names in the e1..e5 basis)."""
        symbolic = any(is_symbol(v) for v in blades.values())
        arr = np.zeros(N_BLADES, dtype=object if symbolic else np.float64)
        for name, value in blades.items():
            idx, sign = blade_index(name)
            arr[idx] = arr[idx] + sign * value
        return cls(arr)

    @classmethod
    def vector(cls, components: Iterable[Any]) -> Multivector:
        """Grade-1 multivector from 3 (e1..e3) or 5 (e1..e5) components."""
        comps = np.asarray(
            list(components) if not isinstance(components, np.ndarray) else components
        )
        if comps.shape not in ((3,), (5,)):
            raise ShapeError("components", "(3,) or (5,)", tuple(comps.shape))
        arr = np.zeros(N_BLADES, dtype=object if comps.dtype == object else np.float64)
        arr[1 : 1 + comps.shape[0]] = comps
        return cls(arr)

    # ----------------------------------------------------------------- access
    @property
    def is_symbolic(self) -> bool:
        """True when the coefficients are symbols (object array)."""
        return bool(self.coefficients.dtype == object)

    def __getitem__(self, name: str) -> Any:
        """Coefficient of a blade by name in the e1..e5 basis: ``A["e12"]``, ``A["1"]``."""
        idx, sign = blade_index(name)
        value = self.coefficients[idx]
        return value if sign > 0 else -value

    def __float__(self) -> float:
        if self.is_symbolic:
            raise InvalidInputError("float() of a symbolic multivector; use A['1']")
        rest = float(np.max(np.abs(self.coefficients[1:])))
        if rest > DEFAULT_ATOL * max(1.0, abs(float(self.coefficients[0]))):
            raise InvalidInputError(
                f"float() needs a scalar-valued multivector; this one has non-scalar parts "
                f"up to {rest:.3g}: take A.grade(0) or A['1'] first"
            )
        return float(self.coefficients[0])

    # ----------------------------------------------------------------- linear structure
    def __add__(self, other: Operand) -> Multivector:
        o = _coerce(other)
        if o is None:
            return NotImplemented
        return Multivector.wrap(self.coefficients + o.coefficients)

    __radd__ = __add__

    def __sub__(self, other: Operand) -> Multivector:
        o = _coerce(other)
        if o is None:
            return NotImplemented
        return Multivector.wrap(self.coefficients - o.coefficients)

    def __rsub__(self, other: Operand) -> Multivector:
        o = _coerce(other)
        if o is None:
            return NotImplemented
        return Multivector.wrap(o.coefficients - self.coefficients)

    def __neg__(self) -> Multivector:
        return Multivector.wrap(-self.coefficients)

    def __pos__(self) -> Multivector:
        return self

    def __truediv__(self, other: Operand) -> Multivector:
        if isinstance(other, Multivector):
            return self * other.inverse()
        if is_scalar_like(other):
            check_finite_scalar(other)
            if not is_symbol(other) and float(other) == 0.0:
                raise NotInvertibleError("division of a multivector by zero")
            if is_symbol(other):
                return Multivector.wrap(scale(self.coefficients, 1.0 / other))
            return _checked_scaled(self.coefficients / other)
        return NotImplemented

    def __rtruediv__(self, other: Operand) -> Multivector:
        if is_scalar_like(other):
            return self.inverse() * other
        return NotImplemented

    # ----------------------------------------------------------------- products
    def _product(self, kind: str, other: Operand, reflected: bool = False) -> Multivector:
        if is_scalar_like(other) and not isinstance(other, Multivector):
            check_finite_scalar(other)
            if kind in ("gp", "outer"):
                return _checked_scaled(scale(self.coefficients, other))
            if kind == "left":  # s ⌋ A = s A ; A ⌋ s = <A>_0 s
                if reflected:
                    return Multivector.wrap(scale(self.coefficients, other))
                return Multivector.scalar(times(_scalar_part(self), other))
            if kind == "right":  # A ⌊ s = s A ; s ⌊ A = <A>_0 s
                if reflected:
                    return Multivector.scalar(times(_scalar_part(self), other))
                return Multivector.wrap(scale(self.coefficients, other))
            if kind == "inner":
                return Multivector.zero()
            return Multivector.scalar(times(_scalar_part(self), other))
        o = _coerce(other)
        if o is None:
            return NotImplemented  # type: ignore[no-any-return]
        a, b = (
            (o.coefficients, self.coefficients)
            if reflected
            else (self.coefficients, o.coefficients)
        )
        return Multivector.wrap(kernels.product(kind, a, b))

    def __mul__(self, other: Operand) -> Multivector:
        if type(other) is Multivector:
            a, b = self.coefficients, other.coefficients
            if a.dtype == _F64 and b.dtype == _F64:  # fast path: one compiled call
                obj = object.__new__(Multivector)
                obj.coefficients = kernels.gp(a, b)
                return obj
        return self._product("gp", other)

    def __rmul__(self, other: Operand) -> Multivector:
        return self._product("gp", other, reflected=True)

    def __xor__(self, other: Operand) -> Multivector:
        return self._product("outer", other)

    def __rxor__(self, other: Operand) -> Multivector:
        return self._product("outer", other, reflected=True)

    def __or__(self, other: Operand) -> Multivector:
        return self._product("inner", other)

    def __ror__(self, other: Operand) -> Multivector:
        return self._product("inner", other, reflected=True)

    def __lshift__(self, other: Operand) -> Multivector:
        return self._product("left", other)

    def __rlshift__(self, other: Operand) -> Multivector:
        return self._product("left", other, reflected=True)

    def __rshift__(self, other: Operand) -> Multivector:
        return self._product("right", other)

    def __rrshift__(self, other: Operand) -> Multivector:
        return self._product("right", other, reflected=True)

    def left_contraction(self, other: Operand) -> Multivector:
        """``self ⌋ other``: grade(other) - grade(self) part of the geometric product."""
        return self._product("left", other)

    def right_contraction(self, other: Operand) -> Multivector:
        """``self ⌊ other``: grade(self) - grade(other) part of the geometric product."""
        return self._product("right", other)

    def scalar_product(self, other: Operand) -> Multivector:
        """``<self other>_0`` as a multivector."""
        return self._product("scalar", other)

    def commutator(self, other: Multivector) -> Multivector:
        """Commutator product ``self ×̄ other = ½(self other - other self)`` (eq. 2)."""
        return (self * other - other * self) * 0.5

    def sandwich(self, x: Multivector) -> Multivector:
        """``self x ~self`` (versor application without normalisation)."""
        if not (self.is_symbolic or x.is_symbolic):
            rev = self.coefficients * REVERSE_SIGNS
            return Multivector.wrap(kernels.sandwich(self.coefficients, x.coefficients, rev))
        return self * x * ~self

    # ----------------------------------------------------------------- unary
    def __invert__(self) -> Multivector:
        """Reversion (eq. 15)."""
        return Multivector.wrap(self.coefficients * REVERSE_SIGNS)

    def reverse(self) -> Multivector:
        return ~self

    def involute(self) -> Multivector:
        """Grade involution: (-1)^k on grade k."""
        return Multivector.wrap(self.coefficients * INVOLUTION_SIGNS)

    def conjugate(self) -> Multivector:
        """Clifford conjugate: reversion composed with grade involution."""
        return Multivector.wrap(self.coefficients * CONJUGATE_SIGNS)

    def grade(self, *grades: int) -> Multivector:
        """Projection onto the given grade(s)."""
        for g in grades:
            if not 0 <= g <= 5:
                raise InvalidInputError(f"grade must be in 0..5, got {g}")
        mask = np.isin(GRADES, np.array(grades, dtype=np.int64))
        return Multivector.wrap(
            np.where(mask, self.coefficients, 0.0).astype(self.coefficients.dtype)
        )

    def grades(self, atol: float = DEFAULT_ATOL) -> tuple[int, ...]:
        """The grades present with a coefficient above ``atol`` (numeric values only)."""
        present = np.abs(self.coefficients.astype(np.float64)) > atol
        return tuple(sorted({int(g) for g in GRADES[present]}))

    def dual(self) -> Multivector:
        """Conformal dual ``A* = A I⁻¹ = -A I`` (I = e12345, I² = -1)."""
        return self * _PSEUDOSCALAR_INVERSE

    def undual(self) -> Multivector:
        """Inverse of :meth:`dual`: ``A I``."""
        return self * PSEUDOSCALAR

    def norm2(self) -> float:
        """Signed squared norm ``<A ~A>_0`` (negative for real spheres, zero for points)."""
        return float(kernels.product("scalar", self.coefficients, (~self).coefficients)[0])

    def norm(self) -> float:
        """``sqrt(|<A ~A>_0|)``."""
        return math.sqrt(abs(self.norm2()))

    def normalized(self) -> Multivector:
        """``A / norm(A)``; raises for a null or zero multivector."""
        n = self.norm()
        if n < 1e-300 or not math.isfinite(n):
            raise NotInvertibleError(
                "cannot normalise a multivector whose norm sqrt(|<A ~A>_0|) is zero "
                "(a null vector such as a point, or zero)"
            )
        return Multivector.wrap(self.coefficients / n)

    def inverse(self) -> Multivector:
        """Multiplicative inverse. Versors use ~A/(A ~A); others solve the 32×32 system."""
        if self.is_symbolic:
            rr = self * ~self
            if all(kernels.is_zero(c) for c in rr.coefficients[1:]):
                inv_scale = 1.0 / rr.coefficients[0]
                return Multivector.wrap(scale((~self).coefficients, inv_scale))
            raise NotInvertibleError("symbolic inverse is only available for versors")
        c = self.coefficients
        rr = kernels.product("gp", c, c * REVERSE_SIGNS)
        size = max(1.0, float(np.max(np.abs(c))) ** 2)
        if np.max(np.abs(rr[1:])) <= 1e-12 * size and abs(rr[0]) > 1e-12 * size:
            return Multivector.wrap(c * REVERSE_SIGNS / rr[0])
        left = _left_matrix(c)
        unit = np.zeros(N_BLADES)
        unit[0] = 1.0
        try:
            sol = np.linalg.solve(left, unit)
        except np.linalg.LinAlgError as exc:
            raise NotInvertibleError(f"multivector {self!r} has no inverse") from exc
        if not np.all(np.isfinite(sol)) or np.linalg.cond(left) > 1e12:
            raise NotInvertibleError(f"multivector {self!r} has no inverse")
        return Multivector.wrap(sol)

    # ----------------------------------------------------------------- comparison
    def isclose(self, other: Operand, atol: float = DEFAULT_ATOL, rtol: float = 0.0) -> bool:
        """Coefficient-wise closeness (numeric values)."""
        o = _coerce(other)
        if o is None:
            return False
        return bool(
            np.allclose(
                self.coefficients.astype(np.float64),
                o.coefficients.astype(np.float64),
                atol=atol,
                rtol=rtol,
            )
        )

    def __eq__(self, other: object) -> bool:
        """Equality up to 1e-12 per coefficient (use :meth:`isclose` for another tolerance)."""
        if not isinstance(other, (Multivector, int, float, np.floating)):
            return NotImplemented
        return self.isclose(other)

    # ----------------------------------------------------------------- display
    def __repr__(self) -> str:
        if self.is_symbolic:
            terms = [
                f"({c}) {BLADE_NAMES[i]}"
                for i, c in enumerate(self.coefficients)
                if not kernels.is_zero(c)
            ]
            return " + ".join(terms) if terms else "0"
        from cgactl.display import format_null_basis

        return format_null_basis(self.coefficients)

    __str__ = __repr__


def _checked_scaled(coefficients: NDArray[Any]) -> Multivector:
    """Wrap scaled coefficients, or NonFiniteError when the scaling overflowed."""
    if coefficients.dtype != object and not np.all(np.isfinite(coefficients)):
        bad = int(np.flatnonzero(~np.isfinite(coefficients))[0])
        raise NonFiniteError(
            "scaled multivector", bad, f"{BLADE_NAMES[bad]} overflowed float64; scale down first"
        )
    return Multivector.wrap(coefficients)


def _scalar_part(mv: Multivector) -> Any:
    return mv.coefficients[0]


def _coerce(value: Any) -> Multivector | None:
    if isinstance(value, Multivector):
        return value
    if is_scalar_like(value):
        if isinstance(value, (int, float, np.floating, np.integer)) and not math.isfinite(
            float(value)
        ):
            raise NonFiniteError("scalar operand")
        return Multivector.scalar(value)
    return None


def _left_matrix(c: FloatArray) -> FloatArray:
    """Matrix of X ↦ A X for A with coefficients c."""
    tab = kernels.SPARSE["gp"]
    mat = np.zeros((N_BLADES, N_BLADES))
    for i in range(N_BLADES):
        if c[i] == 0.0:
            continue
        for p in range(int(tab.ptr[i]), int(tab.ptr[i + 1])):
            mat[tab.result[p], tab.cols[p]] += tab.sign[p] * c[i]
    return mat


#: The unit pseudoscalar I = e12345 of G(4,1) (I² = -1): ``cgactl.conformal.I``, and the
#: divisor of :meth:`Multivector.dual`.
PSEUDOSCALAR = Multivector.from_blades({"e12345": 1.0})
_PSEUDOSCALAR_INVERSE = -PSEUDOSCALAR  # I⁻¹ = -I
