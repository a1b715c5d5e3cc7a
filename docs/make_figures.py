"""Draw the sign-convention figure of docs/conventions.md (and the README) in the product's one figure style
(thermoflutter.app.figure_style): python docs/make_figures.py"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from thermal_fe import geometry
from thermoflutter.app.plotting import pyplot, save_figure


def main() -> None:
    plt = pyplot()
    beta = np.radians(30.0)
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.6), gridspec_kw={"width_ratios": [1.7, 1]})
    # side view, XY plane
    L = 6.0
    x = np.linspace(0, L, 100)
    v = -0.05 * x**2  # bends away from the sun
    a.plot([0, L], [0, 0], "k--", lw=1, label="undeformed axis")
    a.plot(x, v, "C0", lw=3, label=r"deformed boom, $V < 0$")
    a.add_patch(plt.Rectangle((-0.4, -0.9), 0.4, 1.8, color="0.6"))
    a.text(-0.2, -1.35, "spacecraft\n(clamp)", ha="center")
    s = geometry.sun_vector(beta)  # unit vector toward the sun
    for x0 in (1.5, 3.0, 4.5):
        p0 = np.array([x0, 0.0]) + 2.6 * s[:2]
        a.annotate("", xy=(x0, 0.05), xytext=p0, arrowprops=dict(arrowstyle="->", color="orange", lw=1.5))
    a.text(*(np.array([4.5, 0.0]) + 2.7 * s[:2]), "sun rays", color="darkorange")
    a.plot([3.0, 3.0], [0, 2.4], "k:", lw=1)
    a.text(2.75, 1.6, r"$\beta$")
    a.annotate("", xy=(0.9, 0), xytext=(0, 0), arrowprops=dict(arrowstyle="->", lw=2))
    a.annotate("", xy=(0, 0.9), xytext=(0, 0), arrowprops=dict(arrowstyle="->", lw=2))
    a.text(0.95, -0.25, "X (root → tip)")
    a.text(0.05, 0.95, "Y (toward the sun)")
    k = 60
    t = np.array([1.0, np.gradient(v, x)[k]])
    t /= np.linalg.norm(t)
    a.annotate("", xy=(x[k] + t[0], v[k] + t[1]), xytext=(x[k], v[k]), arrowprops=dict(arrowstyle="->", color="C3"))
    a.text(x[k] + 0.6, v[k] - 0.5, r"tangent $(1, \partial V/\partial x)$", color="C3")
    a.set_title(r"side view (XY plane): flux factor $\cos(\beta - \partial V/\partial x)$")
    a.set_aspect("equal")
    a.set_xlim(-0.8, 6.8)
    a.set_ylim(-2.2, 2.9)
    a.axis("off")
    a.legend(loc="lower left")
    # cross section
    phi = np.linspace(0, 2 * np.pi, 200)
    lit = np.cos(phi) > 0
    b.plot(np.sin(phi), np.cos(phi), "k", lw=1)
    lit_phi = np.linspace(-np.pi / 2, np.pi / 2, 100)
    b.plot(np.sin(lit_phi), np.cos(lit_phi), color="orange", lw=5, label=r"lit side, $\delta = 1$")
    del lit
    b.annotate("", xy=(0, 1.6), xytext=(0, 0), arrowprops=dict(arrowstyle="->", lw=2))
    b.annotate("", xy=(1.6, 0), xytext=(0, 0), arrowprops=dict(arrowstyle="->", lw=2))
    b.text(0.05, 1.62, "Y (sun)")
    b.text(1.55, -0.18, "Z")
    ang = np.radians(50)
    b.plot([0, np.sin(ang)], [0, np.cos(ang)], "C0")
    b.text(0.25, 0.55, r"$\phi$", color="C0")
    b.text(
        -1.9,
        -1.55,
        "X points into the page ($Z = X \\times Y$);\nwall point $y = R\\cos\\phi$, $z = R\\sin\\phi$;\n"
        r"heating $\propto \max(\cos(\phi + \Omega t), 0)$",
    )
    b.set_aspect("equal")
    b.set_xlim(-2, 2)
    b.set_ylim(-1.8, 2)
    b.axis("off")
    b.set_title("cross section, seen from the root")
    b.legend(loc="upper left")
    out = Path(__file__).with_name("figures") / "geometry.png"
    out.parent.mkdir(exist_ok=True)
    print(save_figure(fig, out))


if __name__ == "__main__":
    main()
