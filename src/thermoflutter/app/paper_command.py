"""``thermoflutter paper [table1|fig4|...|fig16|all]``: regenerate the paper's tables and figures.

One item runs in this process; several (``all``) run on Dask workers like ``sweep`` (``--workers 0``: serially),
each writing its own files, with a progress bar over the items."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from thermoflutter.app.extras import progress_bar, require_extra
from thermoflutter.io.system import InputError
from thermoflutter.paper import ITEMS, Context, PaperError, write_item


def resolve_items(names: list[str]) -> list[str]:
    """The items asked for, in the paper's order; ``all`` is every item. Unknown names: InputError."""
    if not names or "all" in names:
        return list(ITEMS)
    unknown = [n for n in names if n not in ITEMS]
    if unknown:
        raise InputError(f"paper item(s) {', '.join(unknown)} unknown: one of {', '.join(ITEMS)} or all")
    return [n for n in ITEMS if n in names]


def _one(name: str, out: str, dist: str, quick: bool, progress: bool | None) -> dict[str, Any]:
    """One item: its summary, or ``status: failed`` with the error."""
    ctx = Context(Path(out), Path(dist), quick=quick, progress=progress)
    try:
        return write_item(ITEMS[name], ctx)
    except PaperError as exc:
        return {"name": name, "status": "failed", "verdict": str(exc), "files": []}


def _one_on_a_worker(name: str, out: str, dist: str, quick: bool) -> dict[str, Any]:
    """One item as a Dask task, with one BLAS thread per worker like the sweep's."""
    import threadpoolctl

    with threadpoolctl.threadpool_limits(limits=1):
        return _one(name, out, dist, quick, False)


def generate(
    names: list[str], out: Path, dist: Path, *, workers: int = 2, quick: bool = False, progress: bool | None = None
) -> list[dict[str, Any]]:
    """Generate the items; returns their summaries in the paper's order. A failed item is reported
    (``status: failed``) and the others still run."""
    items = resolve_items(names)
    out.mkdir(parents=True, exist_ok=True)
    if len(items) == 1 or workers == 0:
        bar = progress_bar(items, total=len(items), unit="item", enabled=progress if len(items) > 1 else False)
        # one item: its co-simulations' own bars (in a terminal); several: the bar over the items
        inner = progress if len(items) == 1 else False
        return [_one(n, str(out), str(dist), quick, inner) for n in bar]
    require_extra("sweep", "dask", "threadpoolctl")
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)
    done: dict[str, dict[str, Any]] = {}
    try:
        # the co-simulations first: they take longest
        order = sorted(items, key=lambda n: not ITEMS[n].long)
        futures = {client.submit(_one_on_a_worker, n, str(out), str(dist), quick, pure=False): n for n in order}
        bar = progress_bar(total=len(futures), unit="item", enabled=progress)
        for fut in as_completed(futures):
            done[futures[fut]] = fut.result()
            bar.update(1)
        bar.close()
    finally:
        client.close()
        cluster.close()
    return [done[n] for n in items]
