"""Ko & Kim Table 1: the bending frequencies of a composite box cantilever at ply angles 0-90 deg.

The paper gives no box, material or layup for its Table 1. Its *ratios* pin the box's shape
(docs/paper.md, Table 1): c/b ~ 5 (lateral over transverse fundamental), h/b ~ 0.2, L/c ~ 8. This module
computes the table with the project's own section (``beam_fe.thinwall``) and beam FE (``beam_fe.BeamModel``)
code for two boxes:

* :data:`PAPER_BOX`, the box the ratios point to: mid-line 10 x 2 in, wall 0.4 in, L = 80 in;
* :data:`LIBRESCU_SONG_BOX`, the Librescu-Song "standard" box (10 x 2.68 x 0.4 in, L = 80 in), kept as an
  independent check of the FE against exact Timoshenko beams (``tests/structure/test_table1_box.py``).

Both use the Librescu-Song graphite/epoxy (:data:`MATERIAL`), a CUS layup [theta]_6 in every wall with theta
measured from the contour s toward the beam axis (the paper's convention: 0 deg = hoop fibres, 90 deg = axial
fibres; docs/conventions.md), a clamped root with warping restrained, no tip mass, and the wall transverse
shear A44.

The paper's "second lateral" column keeps the ratio 17.37 to the first transverse mode up to 45 deg, against
(4.694/1.875)^2 ... (7.855/1.875)^2 = 17.55 for the third bending mode of a clamped-free beam: it is the third
transverse mode, mislabelled, and is compared as such (``transverse_3``).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from beam_fe import BeamModel, BeamParams, CrossSection
from beam_fe.laminate import Laminate, Material, parse_stacking
from beam_fe.thinwall import BoxSection, SectionProperties, section_properties
from thermoflutter.paper.registry import Context, ItemResult

PSI = 6894.757293168361  # Pa per lbf/in^2
INCH = 0.0254  # m
LB_S2_PER_IN4 = 4.4482216152605 / INCH**4  # lbf s^2/in^4 -> kg/m^3 (1.0687e7)

#: Librescu-Song graphite/epoxy (docs/theory.md, box-beam data set); 1 = fibre, 2 = 3 = transverse.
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


@dataclass(frozen=True)
class Box:
    """A single-cell box cantilever (SI, mid-line dimensions): ``width`` c along Y (lateral bending),
    ``height`` b along Z (transverse bending), ``wall`` h on all four walls, ``length`` L."""

    name: str
    width: float
    height: float
    wall: float
    length: float
    n_plies: int = 6


PAPER_BOX = Box("10 x 2 x 0.4 in box, L = 80 in", 10 * INCH, 2 * INCH, 0.4 * INCH, 80 * INCH)
LIBRESCU_SONG_BOX = Box("Librescu-Song box 10 x 2.68 x 0.4 in, L = 80 in", 0.254, 0.0681, 0.0102, 2.032)

ANGLES = (0, 15, 30, 45, 60, 75, 90)
#: the JSON keys of a row (``thermoflutter paper table1 --json``), rad/s
COLUMNS = ("lateral_1", "lateral_2", "transverse_1", "transverse_2", "transverse_3")

#: Ko & Kim Table 1 (rad/s), the "Present" columns by angle; the paper's "second lateral" column is the third
#: transverse mode (module docstring) and is keyed so.
PAPER_PRESENT: dict[str, tuple[float, ...]] = {
    "lateral_1": (870.3, 880.9, 948.1, 1236.3, 2181.6, 3912.3, 4582.2),
    "transverse_3": (4330.9, 4380.1, 4653.6, 5480.1, 7529.5, 12293.0, 18062.0),
    "transverse_1": (249.3, 252.2, 268.2, 317.4, 441.7, 762.1, 1500.5),
    "transverse_2": (1556.0, 1573.7, 1673.8, 1981.1, 2776.1, 4919.1, 8509.2),
}
#: the paper's Ref. 17 columns (None: blank cell)
PAPER_REF17: dict[str, tuple[float | None, ...]] = {
    "lateral_1": (871, 881, 949, 1236, 2182, 3916, 4583),
    "transverse_3": (None, 4383, 4657, 5490, 7554, 12333, None),
    "transverse_1": (249, 253, 269, 318, 443, 765, 1502),
    "transverse_2": (1558, 1577, 1676, 1985, 2786, 4934, 8502),
}
#: what the paper calls each compared column
PAPER_LABELS = {
    "lateral_1": "lateral fundamental",
    "transverse_3": "lateral second (= third transverse)",
    "transverse_1": "transverse fundamental",
    "transverse_2": "transverse second",
}
#: acceptance of the normalized comparison (the issue's): rms over all entries, and every entry
RMS_LIMIT, ENTRY_LIMIT = 0.05, 0.15


def box_properties(
    theta: float, box: Box = PAPER_BOX, layup: str = "CUS", include_A44: bool = True
) -> SectionProperties:
    """Section coefficients of ``box`` with every wall [theta]_n (theta in degrees from the contour s)."""
    n = box.n_plies
    lam = Laminate(parse_stacking(f"[{theta:g}]{n}", MATERIAL, box.wall / n, angle_from="s"))
    return section_properties(BoxSection(box.width, box.height, lam, layup=layup), include_A44=include_A44)


def cross_section(props: SectionProperties, stiffness: np.ndarray | None = None) -> CrossSection:
    """Beam cross-section from the thin-wall coefficients (``stiffness`` overrides ``props.a``)."""
    return CrossSection(
        stiffness=props.a if stiffness is None else stiffness,
        mass_per_length=props.mass_per_length,
        rotary_inertia_V=props.rotary_inertia_V,
        rotary_inertia_W=props.rotary_inertia_W,
        polar_inertia=props.polar_inertia,
        warping_inertia=props.warping_inertia,
    )


def bending_frequencies(
    section: CrossSection, length: float, n_el: int, n_modes: int = 24
) -> dict[str, tuple[float, float]]:
    """The first two lateral and three transverse modes of the clamped (warping-restrained) cantilever:
    column -> (omega in rad/s, the kinetic-energy share of the mode's own bending direction).

    A mode is named after the DOF group with the largest share of its kinetic energy (``BeamModel.modes``)."""
    model = BeamModel(BeamParams(L=length, tip_mass=0.0, n_el=n_el), section=section)
    found: dict[str, list[tuple[float, float]]] = {"lateral": [], "transverse": []}
    for mode in model.modes(n_modes):
        if mode["type"] in found:
            found[mode["type"]].append((mode["omega_rad_s"], mode["energy_share"][mode["type"]]))
    if len(found["lateral"]) < 2 or len(found["transverse"]) < 3:
        raise RuntimeError(f"fewer than 2 lateral / 3 transverse modes among the first {n_modes}; raise n_modes")
    lat, tra = found["lateral"], found["transverse"]
    return {
        "lateral_1": lat[0],
        "lateral_2": lat[1],
        "transverse_1": tra[0],
        "transverse_2": tra[1],
        "transverse_3": tra[2],
    }


@dataclass
class Table1:
    """The computed table: ``rows[i]`` is {column: omega rad/s} at ``ANGLES[i]``; ``shares`` the energy shares;
    ``mesh_change`` the largest relative change of any entry from ``n_el`` to ``2 n_el`` elements."""

    box: Box
    n_el: int
    rows: list[dict[str, float]]
    shares: list[dict[str, float]]
    mesh_change: float

    def column(self, key: str) -> np.ndarray:
        return np.array([r[key] for r in self.rows])

    def normalized_errors(self) -> dict[str, np.ndarray]:
        """Per compared column, (ours(theta)/ours(0)) / (paper(theta)/paper(0)) - 1 at the six angles > 0."""
        out = {}
        for key, paper in PAPER_PRESENT.items():
            p = np.asarray(paper)
            ours = self.column(key)
            out[key] = (ours / ours[0]) / (p / p[0]) - 1.0
        return {k: v[1:] for k, v in out.items()}

    def level(self) -> dict[str, np.ndarray]:
        """paper / ours per compared column and angle (the absolute level the shape cannot fix)."""
        return {key: np.asarray(p) / self.column(key) for key, p in PAPER_PRESENT.items()}

    def comparison(self) -> dict:
        errs = self.normalized_errors()
        every = np.concatenate(list(errs.values()))
        worst_key = max(errs, key=lambda k: np.abs(errs[k]).max())
        worst_i = int(np.abs(errs[worst_key]).argmax())
        lev = np.concatenate(list(self.level().values()))
        return {
            "normalized_rms": float(math.sqrt(np.mean(every**2))),
            "normalized_max": float(np.abs(every).max()),
            "worst_entry": {
                "column": worst_key,
                "ply_angle_deg": ANGLES[worst_i + 1],
                "error": float(errs[worst_key][worst_i]),
            },
            "level_paper_over_ours": {"min": float(lev.min()), "max": float(lev.max()), "mean": float(lev.mean())},
            "rms_limit": RMS_LIMIT,
            "entry_limit": ENTRY_LIMIT,
        }

    def verdict(self) -> str:
        c = self.comparison()
        ok = c["normalized_rms"] <= RMS_LIMIT and c["normalized_max"] <= ENTRY_LIMIT
        w = c["worst_entry"]
        return (
            f"Table 1 {'reproduced in shape' if ok else 'NOT reproduced'}: every column normalized by its 0 deg value "
            f"agrees with the paper's at {c['normalized_rms']:.1%} rms, worst {c['normalized_max']:.1%} "
            f"({w['column']} at {w['ply_angle_deg']} deg; limits {RMS_LIMIT:.0%} / {ENTRY_LIMIT:.0%}); the absolute "
            f"level is {c['level_paper_over_ours']['min']:.2f}-{c['level_paper_over_ours']['max']:.2f}x ours"
        )

    def as_json_rows(self) -> list[dict[str, float]]:
        """The rows of ``paper table1 --json``: ``ply_angle_deg`` and each column in rad/s as ``<column>_rad_s``,
        and again under its bare name (``lateral_1``, ...; same value, rad/s) for scripts that index by column."""
        return [
            {"ply_angle_deg": float(th), **{f"{k}_rad_s": r[k] for k in COLUMNS}, **{k: r[k] for k in COLUMNS}}
            for th, r in zip(ANGLES, self.rows, strict=True)
        ]

    def as_dict(self) -> dict:
        return {
            "box": asdict(self.box),
            "material": MATERIAL.name,
            "layup": "CUS [theta]6, theta from the contour s toward the beam axis",
            "n_el": self.n_el,
            "mesh_change_to_2n_el": self.mesh_change,
            "rows": self.as_json_rows(),
            "energy_shares": [{"ply_angle_deg": float(t), **s} for t, s in zip(ANGLES, self.shares, strict=True)],
            "paper_present": {k: list(v) for k, v in PAPER_PRESENT.items()},
            "comparison": self.comparison(),
            "verdict": self.verdict(),
        }


def compute(box: Box = PAPER_BOX, n_el: int = 20) -> Table1:
    """The table at ``n_el`` elements, with the mesh change to ``2 n_el`` (3-node elements converge fast: the
    change is ~1e-5)."""
    rows, shares, change = [], [], 0.0
    for th in ANGLES:
        props = box_properties(th, box)
        coarse = bending_frequencies(cross_section(props), box.length, n_el)
        fine = bending_frequencies(cross_section(props), box.length, 2 * n_el)
        rows.append({k: fine[k][0] for k in COLUMNS})
        shares.append({k: fine[k][1] for k in COLUMNS})
        change = max(change, *(abs(fine[k][0] - coarse[k][0]) / fine[k][0] for k in COLUMNS))
    return Table1(box, 2 * n_el, rows, shares, change)


def markdown(table: Table1) -> str:
    """Our table beside the paper's, and the normalized comparison, as Markdown."""
    errs = table.normalized_errors()
    out = [
        f"# Ko & Kim Table 1: {table.box.name}, n_el = {table.n_el}",
        "",
        f"Librescu-Song graphite/epoxy, CUS [theta]_6, theta from the contour s; clamped, warping restrained. "
        f"Mesh change to the half mesh: {table.mesh_change:.1e}.",
        "",
        "## Frequencies (rad/s): ours / Ko & Kim Present",
        "",
        "| ply angle (deg) | " + " | ".join(PAPER_LABELS[k] for k in PAPER_PRESENT) + " | lateral 2 (ours) |",
        "|---|" + "---|" * (len(PAPER_PRESENT) + 1),
    ]
    for i, th in enumerate(ANGLES):
        cells = [f"{table.rows[i][k]:.1f} / {PAPER_PRESENT[k][i]:g}" for k in PAPER_PRESENT]
        out.append(f"| {th} | " + " | ".join(cells) + f" | {table.rows[i]['lateral_2']:.1f} |")
    out += [
        "",
        "## Each column normalized by its 0 deg value: ours / paper - 1",
        "",
        "| ply angle (deg) | " + " | ".join(PAPER_LABELS[k] for k in PAPER_PRESENT) + " |",
        "|---|" + "---|" * len(PAPER_PRESENT),
    ]
    for i, th in enumerate(ANGLES[1:]):
        out.append(f"| {th} | " + " | ".join(f"{errs[k][i]:+.1%}" for k in PAPER_PRESENT) + " |")
    out += ["", table.verdict() + ".", ""]
    return "\n".join(out)


def plot(table: Table1, out) -> None:
    """Each column normalized by its 0 deg value, ours (lines) against the paper's (markers)."""
    from thermoflutter.app.plotting import pyplot, save_figure

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for i, (key, paper) in enumerate(PAPER_PRESENT.items()):
        ours = table.column(key)
        p = np.asarray(paper)
        ax.plot(ANGLES, ours / ours[0], "-", color=f"C{i}", label=f"{PAPER_LABELS[key]}: ours")
        ax.plot(ANGLES, p / p[0], "o", color=f"C{i}", mfc="none", label="Ko & Kim")
    ax.set_xlabel(r"ply angle $\theta$ (deg, from the contour $s$)")
    ax.set_ylabel(r"$\omega(\theta)\,/\,\omega(0^\circ)$ (1)")
    ax.set_xticks(ANGLES)
    ax.set_title(f"Table 1, normalized: {table.box.name}")
    ax.legend(ncol=2)
    save_figure(fig, out)


def item(ctx: Context) -> ItemResult:
    """``thermoflutter paper table1``: the table for :data:`PAPER_BOX`, its PNG, Markdown and verdict."""
    table = compute(PAPER_BOX, n_el=20)
    c = table.comparison()
    ok = c["normalized_rms"] <= RMS_LIMIT and c["normalized_max"] <= ENTRY_LIMIT
    out = ctx.png("table1.png")
    if out is not None:
        plot(table, out)
    return ItemResult(
        table.as_dict(), "trend only" if ok else "not reproducible", table.verdict(), [out], markdown(table)
    )
