"""The master's configuration: :class:`CouplingOptions`, its validation, and its fields as data.

The options follow preCICE's implicit-coupling configuration where there is one (``serial``/``parallel``
schemes, ``relative-convergence-measure``/``absolute-convergence-measure`` on the fixed-point residual,
``min-``/``max-iterations``, ``extrapolation-order``, ``<acceleration:...>`` with IQN-ILS after Degroote,
Bathe & Vierendeels 2009) and MasterSim's step control otherwise (step cut on failure, error-controlled
adaptive step with step doubling or the predictor–corrector difference).

Every field carries its description in the dataclass field metadata, so that a command line (or any other
front end) can generate its flags from the declaration instead of repeating names, defaults and help texts:
:func:`option_fields` lists them; the keys are described there.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

from .acceleration import ACCELERATIONS

SCHEMES = ("gauss-seidel", "jacobi")
NONCONVERGENCE = ("error", "warn")
ERROR_ESTIMATES = ("extrapolation", "doubling")


def _finite_positive(name: str, v: object, allow_none: bool = False, allow_zero: bool = False) -> None:
    if v is None and allow_none:
        return
    ok = isinstance(v, (int, float)) and math.isfinite(v) and (v >= 0 if allow_zero else v > 0)
    if not ok:
        raise ValueError(f"{name} = {v!r} is out of range: must be a finite number {'>=' if allow_zero else '>'} 0")


@dataclass
class CouplingOptions:
    """Coupling configuration (preCICE-style convergence measures, acceleration and MasterSim-style step control).

    Convergence: ``rtol``/``atol`` on the fixed-point residual of every fed-back field, ``min_iterations`` ..
    ``max_iterations`` passes per step, ``on_nonconvergence`` "error" or "warn". Acceleration: ``acceleration``
    (none | constant | aitken | iqn-ils; default iqn-ils), ``relaxation`` (constant w, Aitken's and IQN-ILS's
    initial w; default ``cosim_master.acceleration.DEFAULT_RELAXATION`` of the scheme),
    ``iqn_reuse`` (past steps whose columns IQN-ILS reuses), ``iqn_columns`` (maximum columns), ``iqn_filter``
    (QR2 filter limit). Predictor: ``extrapolation`` 0 or 1. Step cut: ``step_cut`` retries a failed step with
    h/2, h/5, h/10, ... down to ``min_step`` (default: the nominal step / 1000). Adaptive step (``adaptive``):
    ``error_estimate``, ``error_rtol``/``error_atol`` (local error tolerance on the exchanged fields),
    ``max_step``, ``growth``/``shrink`` (limits of the step ratio), ``safety``, ``integrator_order`` (the
    order of the components' time integrators, for the step-doubling estimate). ``order`` is the Gauss–Seidel
    order of the components: the order in which every pass steps them (default: as given).

    Each field's metadata holds its help text, unit and command-line flag (:func:`option_fields`).
    """

    scheme: str = field(
        default="gauss-seidel",
        metadata={
            "help": "coupling scheme: gauss-seidel (the components step in turn, each with the latest outputs; "
            "preCICE serial) or jacobi (every component with the outputs of the previous pass; preCICE "
            "parallel)",
            "choices": SCHEMES,
            "flag": "--coupling",
            "cli": False,
        },
    )
    iterative: bool = field(
        default=True,
        metadata={
            "help": "implicit coupling: iterate every macro step to convergence, with rollback (False: explicit, "
            "one pass per step)",
            "flag": "--explicit",
            "cli": False,
        },
    )
    order: tuple[str, ...] | None = field(
        default=None,
        metadata={
            "help": "the Gauss-Seidel order of the components: the order in which every pass steps them "
            "(default: the order they are given in)",
            "flag": "--order",
            "cli": False,
        },
    )
    rtol: float = field(
        default=1e-8,
        metadata={
            "help": "relative tolerance of the fixed-point residual of every fed-back field, >= 0",
            "flag": "--rtol",
            "unit": "1",
        },
    )
    atol: float = field(
        default=1e-14,
        metadata={
            "help": "absolute tolerance of the fixed-point residual (2-norm) of every fed-back field, in the "
            "field's units, >= 0",
            "flag": "--atol",
            "unit": "field",
        },
    )
    max_iterations: int = field(
        default=50,
        metadata={
            "help": "most coupling passes per macro step, an integer >= 1",
            "flag": "--max-iterations",
            "unit": "1",
        },
    )
    min_iterations: int = field(
        default=1,
        metadata={
            "help": "fewest coupling passes per macro step, an integer in [1, max_iterations]",
            "flag": "--min-iterations",
            "unit": "1",
        },
    )
    on_nonconvergence: str = field(
        default="error",
        metadata={
            "help": "a step that did not converge within max_iterations: error (stop) or warn (accept it with a "
            "warning)",
            "choices": NONCONVERGENCE,
            "flag": "--accept-nonconverged",
            "cli": False,
        },
    )
    extrapolation: int = field(
        default=1,
        metadata={
            "help": "prediction of the fed-back values at the end of a step, as preCICE's extrapolation-order: 0 "
            "the values at its start, 1 linear extrapolation of the last two steps",
            "choices": (0, 1),
            "flag": "--extrapolation",
            "unit": "1",
        },
    )
    acceleration: str = field(
        default="iqn-ils",
        metadata={
            "help": "acceleration of the coupling iterations (preCICE-style): none, constant under-relaxation, "
            "aitken or iqn-ils",
            "choices": ACCELERATIONS,
            "flag": "--acceleration",
        },
    )
    relaxation: float | None = field(
        default=None,
        metadata={
            "help": "constant relaxation, or the initial one of Aitken and IQN-ILS, in (0, 1] (default 0.5 for "
            "constant and Aitken, 1 for IQN-ILS)",
            "type": float,
            "flag": "--relaxation",
            "unit": "1",
        },
    )
    iqn_reuse: int = field(
        default=8,
        metadata={
            "help": "IQN-ILS: past accepted steps whose columns are reused, an integer >= 0",
            "flag": "--iqn-reuse",
            "unit": "1",
        },
    )
    iqn_columns: int = field(
        default=50,
        metadata={
            "help": "IQN-ILS: most columns of the least-squares problem, an integer >= 1",
            "flag": "--iqn-columns",
            "unit": "1",
        },
    )
    iqn_filter: float = field(
        default=1e-2,
        metadata={
            "help": "IQN-ILS: QR2 filter limit, in [0, 1): a column is dropped when its part orthogonal to the "
            "newer columns is below this fraction of its norm",
            "flag": "--iqn-filter",
            "unit": "1",
        },
    )
    step_cut: bool = field(
        default=False,
        metadata={
            "help": "retry a failed macro step (no convergence, or a component rejected it) with h/2, h/5, h/10, "
            "... down to min_step",
            "flag": "--step-cut",
        },
    )
    min_step: float | None = field(
        default=None,
        metadata={
            "help": "smallest step of the step cut and of the adaptive step [s], > 0 (default: the step / 1000 for "
            "the step cut, 1e-6 of the first step for the adaptive step)",
            "type": float,
            "flag": "--min-step",
            "unit": "s",
        },
    )
    adaptive: bool = field(
        default=False,
        metadata={"help": "error-controlled macro step (the given step is the first one)", "flag": "--adaptive"},
    )
    error_estimate: str = field(
        default="doubling",
        metadata={
            "help": "adaptive: the local error estimate, doubling (step doubling: the Richardson estimate of the "
            "integrators' error) or extrapolation (the predictor-corrector difference, cheaper per step; "
            "needs iterative coupling)",
            "choices": ERROR_ESTIMATES,
            "flag": "--error-estimate",
        },
    )
    error_rtol: float = field(
        default=1e-3,
        metadata={
            "help": "adaptive: relative local error tolerance on the exchanged fields, > 0",
            "flag": "--error-rtol",
            "unit": "1",
        },
    )
    error_atol: float = field(
        default=1e-6,
        metadata={
            "help": "adaptive: absolute local error tolerance, in the units of each exchanged field, >= 0",
            "flag": "--error-atol",
            "unit": "field",
        },
    )
    max_step: float | None = field(
        default=None,
        metadata={
            "help": "adaptive: largest macro step [s], > 0 (default: unbounded)",
            "type": float,
            "flag": "--max-step",
            "unit": "s",
        },
    )
    growth: float = field(
        default=2.0,
        metadata={
            "help": "adaptive: largest ratio of the next step to this one, in [1, 10]",
            "flag": "--growth",
            "unit": "1",
        },
    )
    shrink: float = field(
        default=0.2,
        metadata={
            "help": "adaptive: smallest ratio of the next step to this one (after a rejection), in [0.01, 1)",
            "flag": "--shrink",
            "unit": "1",
        },
    )
    safety: float = field(
        default=0.9,
        metadata={"help": "adaptive: safety factor of the proposed step, in [0.1, 1]", "flag": "--safety", "unit": "1"},
    )
    integrator_order: int = field(
        default=2,
        metadata={
            "help": "adaptive, step doubling: the order of the components' time integrators (their local error "
            "goes as h^(order + 1)), an integer >= 1",
            "flag": "--integrator-order",
            "unit": "1",
            "cli": False,
        },
    )

    def validate(self) -> None:
        """Raise :class:`ValueError` naming the first option out of range (and its valid range)."""
        if self.scheme not in SCHEMES:
            raise ValueError(f"coupling scheme {self.scheme!r} is not one of {', '.join(SCHEMES)}")
        for name in ("rtol", "atol", "error_atol"):
            _finite_positive(name, getattr(self, name), allow_zero=True)
        if self.rtol == 0 and self.atol == 0:
            raise ValueError("rtol = 0 and atol = 0: at least one convergence tolerance must be > 0")
        if not (isinstance(self.max_iterations, int) and self.max_iterations >= 1):
            raise ValueError(f"max_iterations = {self.max_iterations!r} is out of range: must be an integer >= 1")
        if not (isinstance(self.min_iterations, int) and 1 <= self.min_iterations <= self.max_iterations):
            raise ValueError(
                f"min_iterations = {self.min_iterations!r} is out of range: "
                f"must be an integer in [1, max_iterations = {self.max_iterations}]"
            )
        if self.extrapolation not in (0, 1):
            raise ValueError(
                f"extrapolation = {self.extrapolation!r} is out of range: must be 0 (previous value) "
                "or 1 (linear extrapolation of the last two steps)"
            )
        if self.acceleration not in ACCELERATIONS:
            raise ValueError(f"acceleration = {self.acceleration!r} is not one of {', '.join(ACCELERATIONS)}")
        if self.relaxation is not None and not (
            isinstance(self.relaxation, (int, float)) and 0.0 < self.relaxation <= 1.0
        ):
            raise ValueError(f"relaxation = {self.relaxation!r} is out of range: must be in (0, 1]")
        if not (isinstance(self.iqn_reuse, int) and self.iqn_reuse >= 0):
            raise ValueError(f"iqn_reuse = {self.iqn_reuse!r} is out of range: must be an integer >= 0 (steps)")
        if not (isinstance(self.iqn_columns, int) and self.iqn_columns >= 1):
            raise ValueError(f"iqn_columns = {self.iqn_columns!r} is out of range: must be an integer >= 1")
        if not (isinstance(self.iqn_filter, (int, float)) and 0.0 <= self.iqn_filter < 1.0):
            raise ValueError(f"iqn_filter = {self.iqn_filter!r} is out of range: must be in [0, 1)")
        if self.on_nonconvergence not in NONCONVERGENCE:
            raise ValueError(
                f"on_nonconvergence = {self.on_nonconvergence!r} is not one of {', '.join(NONCONVERGENCE)}"
            )
        _finite_positive("min_step", self.min_step, allow_none=True)
        _finite_positive("max_step", self.max_step, allow_none=True)
        _finite_positive("error_rtol", self.error_rtol)
        if self.error_estimate not in ERROR_ESTIMATES:
            raise ValueError(f"error_estimate = {self.error_estimate!r} is not one of {', '.join(ERROR_ESTIMATES)}")
        if not (isinstance(self.growth, (int, float)) and 1.0 <= self.growth <= 10.0):
            raise ValueError(f"growth = {self.growth!r} is out of range: must be in [1, 10]")
        if not (isinstance(self.shrink, (int, float)) and 0.01 <= self.shrink < 1.0):
            raise ValueError(f"shrink = {self.shrink!r} is out of range: must be in [0.01, 1)")
        if not (isinstance(self.safety, (int, float)) and 0.1 <= self.safety <= 1.0):
            raise ValueError(f"safety = {self.safety!r} is out of range: must be in [0.1, 1]")
        if not (isinstance(self.integrator_order, int) and self.integrator_order >= 1):
            raise ValueError(f"integrator_order = {self.integrator_order!r} is out of range: must be an integer >= 1")
        if self.adaptive and not self.iterative and self.error_estimate == "extrapolation":
            raise ValueError(
                "adaptive steps with error_estimate = 'extrapolation' need iterative coupling "
                "(the prediction is compared with the converged values); use 'doubling'"
            )


def option_fields() -> tuple[dataclasses.Field[Any], ...]:
    """The fields of :class:`CouplingOptions` in declaration order, each with its name, ``default`` and
    ``metadata``, for front ends that generate their settings from the declaration (the command line's flags).

    Metadata keys (every field has ``help``; the others where they apply):

    * ``help``: what the option does, with its unit and valid range; without the default, which is the
      field's ``default`` (a front end appends it);
    * ``flag``: the command-line flag;
    * ``unit``: the unit of a numeric option: ``"s"``, ``"1"`` (ratios and counts) or ``"field"`` (the units
      of each exchanged field);
    * ``choices``: the allowed values of an option with a fixed set of them;
    * ``type``: the value type where the default (None) does not tell it;
    * ``cli``: False for an option that a command line sets its own way rather than with a flag generated
      from the field: ``scheme`` (``--coupling``, which also offers the monolithic reference), ``iterative``
      (``--explicit``, its negation), ``order`` (``--order``, a comma-separated list), ``on_nonconvergence``
      (``--accept-nonconverged``, the switch to "warn"), ``integrator_order`` (``--integrator-order``, whose
      default is "from the components": thermoflutter's run takes it from the FMUs).
    """
    return dataclasses.fields(CouplingOptions)
