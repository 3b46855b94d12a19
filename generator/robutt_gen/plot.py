"""`robutt-gen plot KB_DIR -o DIR`: one PNG per variable, DIR/<variable>.png,
showing every membership function of that variable over its domain.

The curves are drawn through the sets' own breakpoints (every set type is
piecewise linear, so this is exact, vertical edges included), not sampled.
Output is deterministic: Agg backend, fixed size and colours, no
"Software" or date entry in the PNG metadata, each file written to a
temporary name and renamed into place.
"""
from __future__ import annotations

import io
import os
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402  (after the backend is chosen)

WIDTH_IN, HEIGHT_IN, DPI = 8.0, 3.2, 100
COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2",
           "#7f7f7f", "#bcbd22")


def _polyline(fs, lo: float, hi: float):
    """(xs, ys) of a trapeze-shaped set on [lo, hi], exact at every corner.
    untrapeze is drawn as 1 - trapeze; a triangle is stored as a trapeze."""
    a, b, c, d = fs.pts
    pts = []
    if lo < a:
        pts.append((lo, 0.0))
    if not (a == b == lo):
        pts.append((a, 0.0))
    pts += [(b, 1.0), (c, 1.0)]
    if not (c == d == hi):
        pts.append((d, 0.0))
    if d < hi:
        pts.append((hi, 0.0))
    xs = [p[0] for p in pts]
    ys = [p[1] for p in pts]
    if fs.kind == "untrapeze":
        ys = [1.0 - y for y in ys]
    return xs, ys


EDGE_MARGIN = 0.03  # of the domain's span, beside a singleton at an end


def _x_range(var) -> tuple[float, float]:
    """The domain, widened on a side where a singleton stands at the end:
    on the border its stem and dot would be cut in half."""
    lo, hi = var.lo, var.hi
    pad = EDGE_MARGIN * (hi - lo)
    peaks = {fs.pts[0] for fs in var.sets if fs.kind == "singleton"}
    return (lo - pad if lo in peaks else lo, hi + pad if hi in peaks else hi)


def _figure(var, role: str) -> Figure:
    fig = Figure(figsize=(WIDTH_IN, HEIGHT_IN), dpi=DPI)
    ax = fig.add_subplot(1, 1, 1)
    for i, fs in enumerate(var.sets):
        colour = COLOURS[i % len(COLOURS)]
        if fs.kind == "singleton":
            ax.vlines([fs.pts[0]], 0.0, 1.0, colors=colour, linewidth=2.0, label=fs.name)
            ax.plot([fs.pts[0]], [1.0], "o", color=colour)
        else:
            xs, ys = _polyline(fs, var.lo, var.hi)
            ax.plot(xs, ys, color=colour, linewidth=1.8, label=fs.name)
    what = f"source {var.source}" if role == "input" else f"{var.defuzz}"
    circ = ", circular" if var.circular else ""
    ax.set_title(f"{role} '{var.name}' ({what}{circ})")
    ax.set_xlabel(f"{var.name} [{var.unit}]" if var.unit else var.name)
    ax.set_ylabel("degree")
    ax.set_xlim(*_x_range(var))
    ax.set_ylim(-0.02, 1.08)
    ax.grid(True, linewidth=0.4, alpha=0.5)
    ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize="small", frameon=False)
    fig.subplots_adjust(left=0.08, right=0.84, bottom=0.17, top=0.88)
    return fig


def _write(path: Path, data: bytes) -> None:
    fd, tmp = tempfile.mkstemp(prefix="." + path.name + ".", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def plot_kb(kb, out_dir: Path) -> list[Path]:
    """Draw every input and output variable; returns the PNG paths, inputs
    first, each in declaration order. An output that has the name of an
    input is written to <name>_output.png."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths, taken = [], set()
    for role, variables in (("input", kb.inputs), ("output", kb.outputs)):
        for var in variables:
            stem = var.name if var.name not in taken else f"{var.name}_{role}"
            taken.add(stem)
            buf = io.BytesIO()
            _figure(var, role).savefig(buf, format="png", dpi=DPI, metadata={"Software": None})
            path = out_dir / f"{stem}.png"
            _write(path, buf.getvalue())
            paths.append(path)
    return paths
