"""Ko & Kim (2003) reproduced, table by table and figure by figure: ``thermoflutter paper``.

:data:`ITEMS` lists the paper's tables and figures in the paper's order; each regenerates its PNG, a JSON of
the plotted data and a one-line verdict (:mod:`thermoflutter.paper.registry`). docs/paper.md is the gallery.
"""

from __future__ import annotations

from thermoflutter.paper import dynamics, spinning_figures, stability_figures, table1
from thermoflutter.paper.registry import Context, Item, ItemResult, PaperError, write_item

ITEMS: dict[str, Item] = {
    item.name: item
    for item in (
        Item(
            "table1", "Box beam case: first two eigenfrequencies (rad/s), lateral and transverse bending", table1.item
        ),
        Item("fig4", "Dimensionless natural frequency of the spinning beam", spinning_figures.fig4),
        Item("fig5", "Average and perturbation temperature of the beam; ring at 60 s (5a-5c)", dynamics.fig5, True),
        Item("fig6", "Comparison of the coupled analysis for the unstable beam deflection", dynamics.fig6, True),
        Item("fig7", "Comparison between coupled and uncoupled thermal-structural analysis", dynamics.fig7, True),
        Item("fig8", "Beam deflection with respect to the solar incident angle", dynamics.fig8, True),
        Item("fig9", "Beam deflection with respect to the ply angles of the composite materials", dynamics.fig9, True),
        Item("fig10", "Stability boundary of HST solar array and beam", stability_figures.fig10),
        Item("fig11", "Stability boundary with respect to the length of the isotropic beam", stability_figures.fig11),
        Item("fig12", "Cases A and B in Fig. 11 (12a, 12b)", dynamics.fig12, True),
        Item("fig13", "Stability boundary with respect to the length of the composite beam", stability_figures.fig13),
        Item(
            "fig14", "Stability boundary with respect to the ply angles of the composite beam", stability_figures.fig14
        ),
        Item("fig15", "Stability boundary for the spinning speed of the isotropic beam", spinning_figures.fig15),
        Item("fig16", "Stability boundary for the spinning speed of the composite beam", spinning_figures.fig16),
    )
}

__all__ = ["ITEMS", "Context", "Item", "ItemResult", "PaperError", "write_item"]
