"""abdbeam 0.2.1 (Kollar & Springer thin-walled beam theory) as a test oracle: the classical 4x4 stiffness
[Px, My, Mz, Tx] about the centroid of a polygonal single-cell section with one laminate per segment."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pytest

from beam_fe.laminate import Laminate


def abdbeam_4x4(points: Sequence[tuple[float, float]], laminates: Sequence[Laminate]) -> np.ndarray:
    """Segment i runs from point i to point i+1 (closed) with laminates[i]; abdbeam's laminate x is the beam
    axis, so the angles are theta_axis = 90 - theta_s (B = 0 laminates: the normal sense is moot)."""
    ab = pytest.importorskip("abdbeam")
    sc = ab.Section()
    mts = {}
    for i, lam in enumerate(laminates):
        ablam = ab.Laminate()
        for j, p in enumerate(lam.plies):
            m = p.material
            ablam.ply_materials[j + 1] = ab.PlyMaterial(p.thickness, m.E1, m.E2, m.G12, m.nu12)
        ablam.plies = [[90.0 - p.angle, j + 1] for j, p in enumerate(lam.plies)]
        ablam.symmetry = "T"
        mts[i + 1] = ablam
    n = len(points)
    sc.materials = mts
    sc.points = {i + 1: ab.Point(p[0], p[1]) for i, p in enumerate(points)}
    sc.segments = {i + 1: ab.Segment(i + 1, (i + 1) % n + 1, i + 1) for i in range(n)}
    with np.errstate(divide="ignore", invalid="ignore"):
        sc.calculate_properties()
    return np.abs(sc.p_c)


def in_abdbeam_order(c4: np.ndarray) -> np.ndarray:
    """Our classical 4x4 [extension, bending_V, bending_W, twist] in abdbeam's order (My <-> bending_W)."""
    return np.abs(np.asarray(c4)[np.ix_([0, 2, 1, 3], [0, 2, 1, 3])])
