"""`robutt-gen plot`: one PNG per variable, drawn from the sets themselves,
byte-for-byte reproducible."""
from __future__ import annotations

import struct
import zlib

from genlib import MARMOT, SMALL, robutt_gen, variant
from robutt_gen import pipeline, plot
from robutt_gen.diag import Diagnostics


def _chunks(data: bytes):
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    i, out = 8, []
    while i < len(data):
        n, kind = struct.unpack(">I4s", data[i:i + 8])
        out.append((kind, data[i + 8:i + 8 + n]))
        i += 12 + n
    return out


def _pixels(data: bytes):
    """Decoded RGBA rows of an 8-bit, non-interlaced PNG (what Agg writes)."""
    ch = _chunks(data)
    w, h, depth, ctype = struct.unpack(">IIBB", ch[0][1][:10])
    assert depth == 8 and ctype == 6
    raw = zlib.decompress(b"".join(d for k, d in ch if k == b"IDAT"))
    stride = 4 * w + 1
    colours = set()
    prev = bytearray(4 * w)
    for y in range(h):
        ftype, line = raw[y * stride], bytearray(raw[y * stride + 1:(y + 1) * stride])
        for x in range(len(line)):  # undo the PNG row filters
            a = line[x - 4] if x >= 4 else 0
            b = prev[x]
            c = prev[x - 4] if x >= 4 else 0
            if ftype == 1:
                line[x] = (line[x] + a) & 255
            elif ftype == 2:
                line[x] = (line[x] + b) & 255
            elif ftype == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif ftype == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        colours.update(bytes(line[i:i + 3]) for i in range(0, len(line), 4))
        prev = line
    return w, h, colours


def test_one_png_per_variable_and_deterministic(tmp_path):
    res = robutt_gen("plot", SMALL, "-o", tmp_path / "a")
    assert res.returncode == 0, res.stderr
    names = ["distance", "heading", "speed", "phy", "jog"]
    assert res.stdout.splitlines() == [str(tmp_path / "a" / f"{n}.png") for n in names]
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == sorted(f"{n}.png" for n in names)
    robutt_gen("plot", SMALL, "-o", tmp_path / "b")
    for n in names:
        a = (tmp_path / "a" / f"{n}.png").read_bytes()
        assert a == (tmp_path / "b" / f"{n}.png").read_bytes(), n
        kinds = [k for k, _ in _chunks(a)]
        assert b"tIME" not in kinds
        for k, d in _chunks(a):
            if k in (b"tEXt", b"iTXt", b"zTXt"):
                assert not d.startswith((b"Software", b"Creation Time", b"Date")), d[:40]


def test_the_curves_are_drawn(tmp_path):
    """800 x 320 pixels, with the set colours in them (not a blank frame):
    distance has two sets, drawn in the first two colours."""
    kb = pipeline.load(SMALL, Diagnostics())[0]
    paths = plot.plot_kb(kb, tmp_path)
    w, h, colours = _pixels(paths[0].read_bytes())
    assert (w, h) == (800, 320)
    for hex_colour in plot.COLOURS[:2]:
        assert bytes.fromhex(hex_colour[1:]) in colours, hex_colour
    assert bytes.fromhex(plot.COLOURS[2][1:]) not in colours  # no third set


def test_singletons_and_shared_names(tmp_path):
    """A singleton is a stem; an output named like an input gets its own file."""
    kb_dir = variant(tmp_path, "kb", subs=[
        ("robot_output.xml", "<left><type>triangle</type><a>-30</a><b>-15</b><c>0</c></left>",
         "<left><type>singleton</type><a>-15</a></left>")])
    kb = pipeline.load(kb_dir, Diagnostics())[0]
    kb.outputs[0].name = "distance"   # in memory only: names may coincide
    paths = plot.plot_kb(kb, tmp_path / "out")
    assert [p.name for p in paths] == ["distance.png", "heading.png", "distance_output.png", "phy.png", "jog.png"]


def test_marmot_plots(tmp_path):
    res = robutt_gen("plot", MARMOT, "-o", tmp_path)
    assert res.returncode == 0, res.stderr
    assert len(res.stdout.splitlines()) == 5


def test_plot_of_a_broken_base_fails_like_check(tmp_path):
    from genlib import BROKEN
    res = robutt_gen("plot", BROKEN / "undefined_set", "-o", tmp_path / "p")
    assert res.returncode == 2
    assert not (tmp_path / "p").exists()


def test_polylines_are_exact_at_corners():
    """Vertical edges stay vertical; shoulders at the domain ends have no
    spurious foot; untrapeze is 1 - trapeze."""
    from robutt_gen.model import FuzzySet, Loc
    loc = Loc("x", 1)
    step = FuzzySet("s", "trapeze", (100, 100, 200, 300), loc)
    assert plot._polyline(step, 0, 1000) == ([0, 100, 100, 200, 300, 1000], [0, 0, 1, 1, 0, 0])
    shoulder = FuzzySet("s", "trapeze", (0, 0, 100, 300), loc)
    assert plot._polyline(shoulder, 0, 1000) == ([0, 100, 300, 1000], [1, 1, 0, 0])
    north = FuzzySet("N", "untrapeze", (0, 45, 315, 360), loc)
    assert plot._polyline(north, 0, 360) == ([0, 45, 315, 360], [1, 0, 0, 1])


def test_edge_singletons_are_drawn_whole(tmp_path):
    """Issue 22: a singleton at the domain's end was drawn on the axis
    border, half of its stem and marker cut off. The x range then gets a
    margin on that side (the dot's radius and half the stem clear the
    border); a variable without edge singletons keeps exactly its domain."""
    kb_dir = variant(tmp_path, "kb", subs=[
        ("robot_output.xml", "<left><type>triangle</type><a>-30</a><b>-15</b><c>0</c></left>",
         "<left><type>singleton</type><a>-30</a></left>"),
        ("robot_output.xml", "<right><type>triangle</type><a>0</a><b>15</b><c>30</c></right>",
         "<right><type>singleton</type><a>30</a></right>")])
    kb = pipeline.load(kb_dir, Diagnostics())[0]
    jog = next(v for v in kb.outputs if v.name == "jog")
    fig = plot._figure(jog, "output")
    ax = fig.axes[0]
    fig.canvas.draw()
    lo, hi = ax.get_xlim()
    assert lo < -30 and hi > 30
    # in pixels: each end singleton's dot (markersize 6 pt = 3 pt radius) is inside the axes
    box = ax.get_window_extent()
    r_px = 3 * fig.dpi / 72
    for x, inside in ((-30, lambda px: px - r_px >= box.x0), (30, lambda px: px + r_px <= box.x1)):
        px = ax.transData.transform((x, 1.0))[0]
        assert inside(px), (x, px, box)
    speed = next(v for v in kb.outputs if v.name == "speed")
    assert plot._figure(speed, "output").axes[0].get_xlim() == (speed.lo, speed.hi)
