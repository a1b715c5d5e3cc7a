"""The uniform time grid of a fixed-step run: t_k = t0 + k h from the integer step count k.

Time accumulated step by step (``t += h``) drifts: three steps of 0.1 s give 0.30000000000000004, 3000 give
299.9999999999997. The grid point here is the double nearest to the exact value of t0 + k h, with t0 and h
read as the decimals they print as (``repr``, the shortest decimal that rounds to the double: the value the
user typed, ``--step 0.1`` is 1/10). So three steps of 0.1 s end at 0.3, 3000 at 300.0, and no count drifts:
every point is within half an ulp of the intended time, independent of k. These are also the points of masters
that count integer time ticks (libcosim: nanoseconds, t = count / 1e9, a correctly rounded quotient).

The communication step size of the step from t_k to t_(k+1) is their difference, t_(k+1) - t_k
(:func:`grid_step`), not the nominal h. The two differ by an ulp of t on some steps (0.1, 0.1,
0.09999999999999998, 0.10000000000000003, ... for 0.1 s steps), but only the difference keeps the FMI 2.0
contract that a step ends where the next one starts: t_k + (t_(k+1) - t_k) == t_(k+1) exactly in doubles, so
a component that keeps its own clock (ours do, ``model.t += dt``) stays on the grid bit for bit. It is also
what libcosim passes (its ``to_double_duration``), so the same ``.ssp`` gives the same bits in both masters.
"""

from __future__ import annotations

import math
from fractions import Fraction

# a span is a whole number of steps when it is within this fraction of one step, per step, of a whole number
# (the runner's test for fixed-step FMUs, and the master's choice between a full and a shorter last step)
WHOLE_STEP_RTOL = 1e-9


def _decimal(x: float) -> Fraction:
    """The shortest decimal that rounds to ``x`` (what ``repr`` prints), as an exact fraction."""
    return Fraction(repr(float(x)))


class TimeGrid:
    """t_k = t0 + k h, each point correctly rounded (the double nearest to the exact decimal value)."""

    __slots__ = ("t0", "h", "_a", "_c", "_den")

    def __init__(self, t0: float, h: float) -> None:
        if not (math.isfinite(t0) and math.isfinite(h) and h > 0):
            raise ValueError(f"time grid t0 = {t0!r}, h = {h!r}: both must be finite and h > 0")
        self.t0 = float(t0)
        self.h = float(h)
        a, c = _decimal(t0), _decimal(h)
        den = math.lcm(a.denominator, c.denominator)
        # t_k = (_a + k _c) / _den exactly; int / int is correctly rounded in Python
        self._a = a.numerator * (den // a.denominator)
        self._c = c.numerator * (den // c.denominator)
        self._den = den

    def __call__(self, k: int) -> float:
        """The grid point after k steps (k = 0: exactly t0)."""
        if k == 0:
            return self.t0
        return (self._a + k * self._c) / self._den

    def steps(self, t_end: float) -> tuple[int, bool]:
        """(n, whole): the number of steps from t0 that reach ``t_end`` (at least 1) and whether the span is a
        whole number of steps, to ``WHOLE_STEP_RTOL`` per step (then every step is h and the last one ends at
        t_end; else the last step is the shorter remainder t_end - t_(n-1))."""
        span = (_decimal(t_end) - _decimal(self.t0)) / _decimal(self.h)  # exact, in steps
        nearest = round(span)
        if nearest >= 1 and abs(span - nearest) <= WHOLE_STEP_RTOL * max(1, nearest):
            return int(nearest), True
        return max(1, math.ceil(span)), False


def grid_step(t: float, t_next: float) -> float:
    """The communication step size from grid point ``t`` to the next one, ``t_next - t``.

    The subtraction is exact (Sterbenz: t_next / 2 <= t <= t_next for every step after the first from t = 0, and
    exact from 0 too), so ``t + grid_step(t, t_next) == t_next`` in doubles."""
    return t_next - t
