"""Ko & Kim Table 1 structure for the documented Librescu-Song "standard" CUS box (structure notes §1.1-1.3).

The paper does not give the box of its Table 1. This script computes the same table (first two lateral and
first two transverse bending frequencies, rad/s, ply angles 0-90 deg) for the box that the structure notes
(§1.2) propose, with the project's own section (``beam_fe.thinwall``) and beam FE (``beam_fe.BeamModel``) code:

* graphite/epoxy E_L = 30e6 psi, E_T = 0.75e6 psi, G_LT = 0.37e6 psi (G12 = G13), G_TT = 0.45e6 psi (G23),
  nu_LT = nu_TT = 0.25, rho = 14.3e-5 lb s^2/in^4;
* single-cell box, mid-line width c = 0.254 m (10 in, along Y: "lateral" bending), mid-line depth
  b = 0.0681 m (2.68 in, along Z: "transverse" bending), wall h = 0.0102 m (0.4 in), length L = 2.032 m (80 in);
* CUS layup [theta]_6 in every wall, theta measured from the contour s toward the beam axis (0 deg = hoop fibres,
  90 deg = axial fibres); a single-angle stack has B = 0, so the ply count does not matter;
* cantilever, clamped with warping restrained at the root, no tip mass; wall transverse shear A44 included.

Usage::

    python examples/table1_box.py                  # n_el = 20, convergence check against 2 n_el
    python examples/table1_box.py --n-el 10 --out /tmp/table1.md

The markdown (convergence table, our table beside the paper's, ratios, trends) is printed and, with ``--out``,
written to a file. Discussion: docs/table1.md.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from beam_fe import BeamModel, BeamParams, CrossSection
from beam_fe.laminate import Laminate, Material, parse_stacking
from beam_fe.thinwall import BoxSection, SectionProperties, section_properties

PSI = 6894.757293168361  # Pa
LB_S2_PER_IN4 = 4.4482216152605 / 0.0254**4  # lbf s^2/in^4 -> kg/m^3 (= 1.0687e7)

#: Librescu-Song graphite/epoxy (structure notes §1.2, [recalled]); 1 = fibre, 2 = 3 = transverse.
MATERIAL = Material(
    "Librescu-Song gr/ep",
    E1=30e6 * PSI,
    E2=0.75e6 * PSI,
    G12=0.37e6 * PSI,
    nu12=0.25,
    rho=14.3e-5 * LB_S2_PER_IN4,
    E3=0.75e6 * PSI,
    G13=0.37e6 * PSI,
    G23=0.45e6 * PSI,
    nu23=0.25,
)

#: Documented box (structure notes §1.2), SI, mid-line dimensions.
BOX = {"width": 0.254, "height": 0.0681, "wall": 0.0102, "length": 2.032, "n_plies": 6}

ANGLES = (0, 15, 30, 45, 60, 75, 90)
MODE_KEYS = ("lat1", "lat2", "tra1", "tra2")
MODE_LABELS = {"lat1": "lateral 1", "lat2": "lateral 2", "tra1": "transverse 1", "tra2": "transverse 2"}

#: Ko & Kim Table 1 (rad/s): angle -> {mode: (Ref. 17, Present)}; None = blank cell in the paper.
PAPER: dict[int, dict[str, tuple[float | None, float]]] = {
    0: {"lat1": (871, 870.3), "lat2": (None, 4330.9), "tra1": (249, 249.3), "tra2": (1558, 1556)},
    15: {"lat1": (881, 880.9), "lat2": (4383, 4380.1), "tra1": (253, 252.2), "tra2": (1577, 1573.7)},
    30: {"lat1": (949, 948.1), "lat2": (4657, 4653.6), "tra1": (269, 268.2), "tra2": (1676, 1673.8)},
    45: {"lat1": (1236, 1236.3), "lat2": (5490, 5480.1), "tra1": (318, 317.4), "tra2": (1985, 1981.1)},
    60: {"lat1": (2182, 2181.6), "lat2": (7554, 7529.5), "tra1": (443, 441.7), "tra2": (2786, 2776.1)},
    75: {"lat1": (3916, 3912.3), "lat2": (12333, 12293), "tra1": (765, 762.1), "tra2": (4934, 4919.1)},
    90: {"lat1": (4583, 4582.2), "lat2": (None, 18062), "tra1": (1502, 1500.5), "tra2": (8502, 8509.2)},
}


def box_properties(theta: float, layup: str = "CUS", include_A44: bool = True) -> SectionProperties:
    """Section coefficients of the documented box with every wall [theta]_n (theta from s, degrees)."""
    n = BOX["n_plies"]
    lam = Laminate(parse_stacking(f"[{theta:g}]{n}", MATERIAL, BOX["wall"] / n, angle_from="s"))
    return section_properties(BoxSection(BOX["width"], BOX["height"], lam, layup=layup), include_A44=include_A44)


def cross_section(props: SectionProperties, stiffness=None) -> CrossSection:
    """Beam cross-section from the thin-wall coefficients (``stiffness`` overrides ``props.a``)."""
    return CrossSection(
        stiffness=props.a if stiffness is None else stiffness,
        mass_per_length=props.mass_per_length,
        rotary_inertia_V=props.rotary_inertia_V,
        rotary_inertia_W=props.rotary_inertia_W,
        polar_inertia=props.polar_inertia,
        warping_inertia=props.warping_inertia,
    )


def bending_frequencies(section: CrossSection, n_el: int, n_modes: int = 16) -> dict[str, tuple[float, float]]:
    """First two lateral and transverse modes of the clamped (warping-restrained) cantilever.

    Returns mode key -> (omega in rad/s, kinetic-energy share of the mode's own type).
    """
    model = BeamModel(BeamParams(L=BOX["length"], tip_mass=0.0, n_el=n_el), section=section)
    found: dict[str, list[tuple[float, float]]] = {"lateral": [], "transverse": []}
    for mode in model.modes(n_modes):
        if mode["type"] in found:
            found[mode["type"]].append((mode["omega_rad_s"], mode["energy_share"][mode["type"]]))
    if len(found["lateral"]) < 2 or len(found["transverse"]) < 2:
        raise RuntimeError(f"fewer than two lateral/transverse modes among the first {n_modes}; raise n_modes")
    return {
        "lat1": found["lateral"][0],
        "lat2": found["lateral"][1],
        "tra1": found["transverse"][0],
        "tra2": found["transverse"][1],
    }


def compute(n_el: int) -> dict[int, dict[str, tuple[float, float]]]:
    """The table for all ply angles at ``n_el`` elements."""
    return {th: bending_frequencies(cross_section(box_properties(th)), n_el) for th in ANGLES}


def _f(x: float | None, fmt: str = ".1f") -> str:
    return "-" if x is None else format(x, fmt)


def markdown(n_el: int, ours: dict, fine: dict) -> str:
    """Convergence table, table beside the paper's, ratios and trends, as markdown."""
    out = [
        f"# Ko & Kim Table 1 structure: documented CUS box, n_el = {n_el} (3-node elements)",
        "",
        f"Box (mid-line): width {BOX['width']} m, depth {BOX['height']} m, wall {BOX['wall']} m, "
        f"L = {BOX['length']} m; [theta]_{BOX['n_plies']} CUS, theta from s; clamped, warping restrained.",
        "",
        f"## Mesh convergence: omega(n_el = {n_el}) and relative change to n_el = {2 * n_el}",
        "",
        "| ply angle | " + " | ".join(MODE_LABELS[k] for k in MODE_KEYS) + " |",
        "|---|" + "---|" * len(MODE_KEYS),
    ]
    worst = 0.0
    for th in ANGLES:
        cells = []
        for k in MODE_KEYS:
            w0, w1 = ours[th][k][0], fine[th][k][0]
            rel = (w1 - w0) / w1
            worst = max(worst, abs(rel))
            cells.append(f"{w0:.2f} ({rel:+.1e})")
        out.append(f"| {th} | " + " | ".join(cells) + " |")
    out += [
        "",
        f"Largest relative change from n_el = {n_el} to {2 * n_el}: {worst:.1e}.",
        "",
        "## Frequencies (rad/s): ours beside Ko & Kim Table 1 (Ref. 17 / Present)",
        "",
        "Each cell: ours | Ref. 17 | Ko & Kim present | ours / present. Ours at n_el = "
        f"{2 * n_el}; (share) = kinetic-energy share of the named bending direction when below 0.95.",
        "",
        "| ply angle | " + " | ".join(f"{MODE_LABELS[k]}: ours | Ref.17 | K&K | ratio" for k in MODE_KEYS) + " |",
        "|---|" + "---|---|---|---|" * len(MODE_KEYS),
    ]
    for th in ANGLES:
        cells = []
        for k in MODE_KEYS:
            w, share = fine[th][k]
            ref17, kk = PAPER[th][k]
            tag = f" ({share:.2f})" if share < 0.95 else ""
            cells.append(f"{w:.1f}{tag} | {_f(ref17, '.0f')} | {kk:g} | {w / kk:.3f}")
        out.append(f"| {th} | " + " | ".join(cells) + " |")

    ours_w = {th: {k: fine[th][k][0] for k in MODE_KEYS} for th in ANGLES}
    paper_w = {th: {k: PAPER[th][k][1] for k in MODE_KEYS} for th in ANGLES}
    trends = [(f"{MODE_LABELS[k]}: f(theta)/f(0)", lambda t, th, k=k: t[th][k] / t[0][k]) for k in MODE_KEYS]
    trends += [
        ("lateral 1 / transverse 1", lambda t, th: t[th]["lat1"] / t[th]["tra1"]),
        ("lateral 2 / lateral 1", lambda t, th: t[th]["lat2"] / t[th]["lat1"]),
        ("transverse 2 / transverse 1", lambda t, th: t[th]["tra2"] / t[th]["tra1"]),
    ]
    out += [
        "",
        "## Trends (ours / Ko & Kim present)",
        "",
        "| quantity | " + " | ".join(f"{th} deg" for th in ANGLES) + " |",
        "|---|" + "---|" * len(ANGLES),
    ]
    for name, fn in trends:
        out.append(f"| {name} | " + " | ".join(f"{fn(ours_w, th):.2f} / {fn(paper_w, th):.2f}" for th in ANGLES) + " |")
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-el", type=int, default=20, help="elements of the coarse mesh (default 20)")
    parser.add_argument("--out", type=Path, default=None, help="also write the markdown to this file")
    args = parser.parse_args(argv)
    text = markdown(args.n_el, compute(args.n_el), compute(2 * args.n_el))
    print(text, end="")
    if args.out is not None:
        args.out.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
