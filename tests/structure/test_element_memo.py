"""The element matrices are kept per (section, mesh) in the process (beam_fe.element._MEMO): a second BeamModel
with the same section and mesh takes them, bit for bit, without the contraction; another section or mesh gets its
own; the kept arrays are read-only, so that no model can change another's."""

from __future__ import annotations

import numpy as np
import pytest

from beam_fe import BeamModel, BeamParams
from beam_fe import element as el


def test_a_repeated_build_takes_the_kept_matrices_bit_for_bit(monkeypatch: pytest.MonkeyPatch) -> None:
    first = BeamModel(BeamParams(L=4.321))
    calls = []
    real_einsum = np.einsum
    monkeypatch.setattr(el.np, "einsum", lambda *a, **k: calls.append(a[0]) or real_einsum(*a, **k))
    again = BeamModel(BeamParams(L=4.321, zeta=0.01))  # the damping does not enter K_e or M_e
    assert "g,e,egki,ekl,eglj->eij" not in calls
    assert np.array_equal(first.K_E, again.K_E) and np.array_equal(first.M, again.M)
    other = BeamModel(BeamParams(L=4.322))  # another mesh: its own matrices
    assert calls.count("g,e,egki,ekl,eglj->eij") >= 2
    assert not np.array_equal(first.K_E, other.K_E)


def test_kept_matrices_are_read_only_and_equal_a_fresh_contraction() -> None:
    le = np.full(4, 0.25)
    a = np.diag(np.arange(1.0, 8.0))
    kept = el.element_stiffness(a, le)
    assert not kept.flags.writeable
    with pytest.raises(ValueError):
        kept[0, 0, 0] = 1.0
    xi, w = el.gauss(5, float)
    b = el.strain_matrices(xi, le, True, float)
    fresh = np.einsum("g,e,egki,ekl,eglj->eij", w, le / 2, b, np.broadcast_to(a, (4, 7, 7)), b)
    assert np.array_equal(kept, fresh)
