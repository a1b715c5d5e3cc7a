"""Acceleration of the coupling fixed-point iteration x -> H(x) (preCICE's ``<acceleration:...>``).

Every scheme sees, after pass k of a macro step, the values ``x_k`` that were delivered to the components
and the values ``x~_k = H(x_k)`` that the pass produced for the same connections (the fed-back fields of
Gauss–Seidel, all fields of Jacobi, concatenated), and returns the input ``x_(k+1)`` of the next pass.
With ``r_k = x~_k - x_k`` (the interface residual):

* ``none``:     x_(k+1) = x~_k                                  (plain fixed-point iteration)
* ``constant``: x_(k+1) = x_k + w r_k,  0 < w <= 1              (constant under-relaxation)
* ``aitken``:   w_k = -w_(k-1) r_(k-1).(r_k - r_(k-1)) / |r_k - r_(k-1)|^2, starting each step from the
                initial relaxation (Irons & Tuck 1969; Küttler & Wall 2008, eq. 44)
* ``iqn-ils``:  interface quasi-Newton with an inverse Jacobian from least squares (Degroote, Bathe &
                Vierendeels 2009, eq. 30): with the columns V = [r_(i+1) - r_i] and W = [x~_(i+1) - x~_i] of
                this step and of up to ``reuse`` previous steps,

                    alpha = argmin |V alpha + r_k|_2,    x_(k+1) = x~_k + W alpha,

                solved by a QR decomposition of the (field-scaled) V with preCICE's QR2 filter: a column is
                dropped when its part orthogonal to the newer columns is below ``filter_limit`` of its norm
                (Haelterman et al. 2016). With no columns yet, x_(k+1) = x_k + w_0 r_k.

Each field is scaled by the norm of its values in the first pass of the step (preCICE's ``value``
preconditioner) so that fields of different units weigh alike in the least-squares problem; the stored
columns are unscaled, the scaling is applied when solving.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any, cast

import numpy as np
import numpy.typing as npt

_ALL = np.logical_and.reduce  # ndarray.all without its Python wrapper

ACCELERATIONS = ("none", "constant", "aitken", "iqn-ils")
# relaxation when none is given: constant and Aitken start from 0.5 (preCICE's usual choice); IQN-ILS takes
# the plain fixed-point update in the first pass without columns (w0 = 1), so that a step whose prediction
# is exact, or a component that ignores its inputs, costs two passes from the first step on
DEFAULT_RELAXATION = {"none": 1.0, "constant": 0.5, "aitken": 0.5, "iqn-ils": 1.0}

FloatArray = npt.NDArray[np.float64]
IndexArray = npt.NDArray[np.intp]
# IQN-ILS's memory across steps: the columns (V, W) of the past steps by step size, and the current step size
_IQNSnapshot = tuple[dict[float, list[tuple[FloatArray, FloatArray]]], float | None]


@dataclass
class AccelerationStats:
    """Quasi-Newton bookkeeping of one macro step (for the iteration log)."""

    columns: int = 0
    deleted_columns: int = 0


class Acceleration:
    """Base: the plain fixed-point iteration (``none``)."""

    def __init__(self, slices: list[slice]) -> None:
        self.slices = slices
        self.stats = AccelerationStats()

    def start_step(self, h: float) -> None:
        """A new macro step (or a retry of one) of size h begins."""
        self.stats = AccelerationStats()

    def next_input(self, k: int, x: FloatArray, x_tilde: FloatArray) -> FloatArray:
        """Input of pass k + 1 from the delivered ``x`` and the produced ``x_tilde`` of pass k."""
        return x_tilde

    def end_step(self, accepted: bool) -> None:
        """The step was accepted (its information may be reused) or rejected (rolled back)."""

    def snapshot(self) -> object:
        """Opaque copy of the state kept across steps (restored when a step is rejected)."""
        return None

    def restore(self, snap: object) -> None:
        """Undo every step after :meth:`snapshot`."""


class ConstantRelaxation(Acceleration):
    """x_(k+1) = x_k + w r_k."""

    def __init__(self, slices: list[slice], relaxation: float) -> None:
        super().__init__(slices)
        self.w = relaxation

    def next_input(self, k: int, x: FloatArray, x_tilde: FloatArray) -> FloatArray:
        return x + self.w * (x_tilde - x)


class Aitken(Acceleration):
    """Aitken's dynamic relaxation on the concatenated residual (preCICE ``aitken``)."""

    def __init__(self, slices: list[slice], relaxation: float) -> None:
        super().__init__(slices)
        self.w0 = relaxation
        self._r_prev: FloatArray | None = None
        self._w = relaxation

    def start_step(self, h: float) -> None:
        super().start_step(h)
        self._r_prev = None
        self._w = self.w0

    def next_input(self, k: int, x: FloatArray, x_tilde: FloatArray) -> FloatArray:
        r = x_tilde - x
        if self._r_prev is not None:
            dr = r - self._r_prev
            denom = float(dr @ dr)
            if denom > 0.0:
                self._w = -self._w * float(self._r_prev @ dr) / denom
        self._r_prev = r
        return x + self._w * r


class IQNILS(Acceleration):
    """Interface quasi-Newton, inverse Jacobian by least squares, with reuse of past steps and QR2 filter."""

    def __init__(
        self,
        slices: list[slice],
        initial_relaxation: float,
        reuse: int = 8,
        max_columns: int = 50,
        filter_limit: float = 1e-2,
    ) -> None:
        super().__init__(slices)
        self.w0 = initial_relaxation
        self.reuse = reuse
        self.max_columns = max_columns
        self.filter_limit = filter_limit
        self._banks: dict[float, deque[tuple[FloatArray, FloatArray]]] = {}  # step size -> its columns
        self._past: deque[tuple[FloatArray, FloatArray]] = deque()  # (V, W) of accepted steps, newest last
        self._past_v: FloatArray | None = None  # the past columns side by side, newest first
        self._past_w: FloatArray | None = None
        self._h: float | None = None
        self._v: list[FloatArray] = []  # this step's columns, oldest first
        self._w: list[FloatArray] = []
        self._r_prev: FloatArray | None = None
        self._xt_prev: FloatArray | None = None
        self._scale: FloatArray | None = None

    MAX_BANKS = 4

    def start_step(self, h: float) -> None:
        super().start_step(h)
        if self._h is None or abs(h - self._h) > 1e-2 * self._h:
            # the interface Jacobian depends on the step: each step size (within 1 %) has its own columns,
            # so that alternating sizes (step doubling: h and h/2) keep their reuse
            key = next((k for k in self._banks if abs(h - k) <= 1e-2 * k), None)
            if key is None:
                key = h
                self._banks[key] = deque()
                while len(self._banks) > self.MAX_BANKS:
                    self._banks.pop(next(iter(self._banks)))
            self._past = self._banks[key]
            self._stack_past()
        self._h = h
        self._v, self._w = [], []
        self._r_prev = self._xt_prev = None
        self._scale = None

    def _relaxed(self, x: FloatArray, x_tilde: FloatArray, r: FloatArray) -> FloatArray:
        """x + w0 r without columns; exactly x~ for w0 = 1 (x + (x~ - x) may differ from x~ in the last bit)."""
        return x_tilde if self.w0 == 1.0 else x + self.w0 * r

    def _weights(self, x_tilde: FloatArray) -> FloatArray:
        w = np.ones(x_tilde.shape)  # (np.ones_like: two Python-level calls)
        for s in self.slices:
            n = math.sqrt(float(x_tilde[s] @ x_tilde[s]))
            w[s] = 1.0 / n if n > 0.0 and math.isfinite(n) else 1.0
        return w

    def next_input(self, k: int, x: FloatArray, x_tilde: FloatArray) -> FloatArray:
        r = x_tilde - x
        scale = self._scale if self._scale is not None else self._weights(x_tilde)
        self._scale = scale
        if self._r_prev is not None and self._xt_prev is not None:  # both set after the first pass
            self._v.append(r - self._r_prev)
            self._w.append(x_tilde - self._xt_prev)
        self._r_prev, self._xt_prev = r, x_tilde
        # newest first: this step's columns, then the past steps' (newest step first)
        v_blocks = [np.column_stack(self._v[::-1])] if self._v else []
        w_blocks = [np.column_stack(self._w[::-1])] if self._w else []
        if self._past_v is not None and self._past_w is not None:  # both set together
            v_blocks.append(self._past_v)
            w_blocks.append(self._past_w)
        if not v_blocks:
            return self._relaxed(x, x_tilde, r)
        v = np.hstack(v_blocks)[:, : self.max_columns] if len(v_blocks) > 1 else v_blocks[0][:, : self.max_columns]
        w = np.hstack(w_blocks)[:, : self.max_columns] if len(w_blocks) > 1 else w_blocks[0][:, : self.max_columns]
        alpha, kept = self._least_squares(v, r, scale)
        self.stats.columns = len(kept)
        self.stats.deleted_columns = v.shape[1] - len(kept)
        if not len(kept):
            return self._relaxed(x, x_tilde, r)
        return x_tilde + w[:, kept] @ alpha

    def _least_squares(
        self, v: FloatArray, r: FloatArray, d: FloatArray
    ) -> tuple[npt.NDArray[np.floating[Any]], IndexArray]:
        """alpha = argmin |D (V alpha + r)| (D = diag(d), the field scaling) over the columns that pass the QR2
        filter; returns alpha and the indices of the kept columns.

        With the columns ordered newest first, |R_jj| of V's QR decomposition is the norm of column j's part
        orthogonal to the newer columns; columns with |R_jj| < ``filter_limit`` |v_j| are dropped and the
        decomposition repeated until none is. R comes from the Cholesky factor of the Gram matrix V^T V (the
        same R up to signs; m <= 50 columns, so this is one small matmul instead of a QR of the n x m matrix):
        the filter bounds the condition number of the kept columns, so squaring it costs no accuracy that a
        quasi-Newton update needs (the convergence test is on the next pass's residual)."""
        # (ndarray methods and ufunc reductions rather than np.diagonal, np.flatnonzero and ndarray.all, whose
        # Python wrappers cost more than these small arrays' arithmetic; the same values)
        vs = d[:, None] * v
        gram = vs.T @ vs
        norms = np.sqrt(gram.diagonal())
        kept = ((norms > 0.0) & np.isfinite(norms)).nonzero()[0][: vs.shape[0]]
        rhs_all = -(vs.T @ (d * r))
        while len(kept):
            g = gram if len(kept) == len(gram) else gram[np.ix_(kept, kept)]
            try:
                chol = np.linalg.cholesky(g)
                ok = chol.diagonal() >= self.filter_limit * norms[kept]
            except np.linalg.LinAlgError:  # numerically dependent columns: drop the worst by pivoted QR
                _, upper = np.linalg.qr(vs[:, kept])
                ok = np.abs(upper.diagonal()) >= self.filter_limit * norms[kept]
                if _ALL(ok):
                    ok[-1] = False
            if _ALL(ok):
                return np.linalg.solve(g, rhs_all[kept]), kept
            kept = kept[ok]
        return np.zeros(0), kept

    def end_step(self, accepted: bool) -> None:
        if accepted and self._v and self.reuse > 0:
            self._past.append((np.column_stack(self._v[::-1]), np.column_stack(self._w[::-1])))
            while len(self._past) > self.reuse:
                self._past.popleft()
            self._stack_past()
        self._v, self._w = [], []

    def _stack_past(self) -> None:
        if self._past:
            self._past_v = np.hstack([v for v, _ in reversed(self._past)])[:, : self.max_columns]
            self._past_w = np.hstack([w for _, w in reversed(self._past)])[:, : self.max_columns]
        else:
            self._past_v = self._past_w = None

    def snapshot(self) -> object:
        memory: _IQNSnapshot = ({k: list(v) for k, v in self._banks.items()}, self._h)
        return memory

    def restore(self, snap: object) -> None:
        banks, h = cast(_IQNSnapshot, snap)  # made by snapshot()
        self._banks = {k: deque(v) for k, v in banks.items()}
        self._h = h
        key = next((k for k in self._banks if h is not None and abs(h - k) <= 1e-2 * k), None)
        self._past = self._banks[key] if key is not None else deque()
        self._stack_past()


def make_acceleration(
    name: str,
    slices: list[slice],
    relaxation: float | None,
    reuse: int = 8,
    max_columns: int = 50,
    filter_limit: float = 1e-2,
) -> Acceleration:
    """The acceleration scheme ``name`` (one of :data:`ACCELERATIONS`) on a vector made of ``slices``;
    ``relaxation`` None takes the scheme's :data:`DEFAULT_RELAXATION`."""
    if relaxation is None:
        relaxation = DEFAULT_RELAXATION.get(name, 1.0)
    if name == "none":
        return Acceleration(slices)
    if name == "constant":
        return ConstantRelaxation(slices, relaxation)
    if name == "aitken":
        return Aitken(slices, relaxation)
    if name == "iqn-ils":
        return IQNILS(slices, relaxation, reuse=reuse, max_columns=max_columns, filter_limit=filter_limit)
    raise ValueError(f"acceleration = {name!r} is not one of {', '.join(ACCELERATIONS)}")
