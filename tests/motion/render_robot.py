"""Render robutt_robot.h/.c for the motion and CANopen unit tests.

The tests must not wait for (or depend on) the full knowledge compiler, so
this renders only the robot description, through robutt_gen.render's
renderer and with a fixed, obviously fake fingerprint.

usage: python tests/motion/render_robot.py KB_DIR OUT_DIR
"""
from __future__ import annotations

import sys
from pathlib import Path

from robutt_gen import render, robot
from robutt_gen.diag import Diagnostics

TEST_FINGERPRINT = "7e570000" + "0" * 56


def renderer():
    """robutt_gen.render's own renderer (its jinja2 settings and filters)."""
    return render.make_renderer(dict(kb_name="robot-test", fingerprint=TEST_FINGERPRINT, format_version=1))


def main(argv) -> int:
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 1
    diags = Diagnostics()
    rb = robot.load_robot(Path(argv[1]), diags)
    for d in sorted(diags.items):
        print(d, file=sys.stderr)
    if rb is None:
        return 2
    out = Path(argv[2])
    out.mkdir(parents=True, exist_ok=True)
    for name, text in robot.render_robot(rb, renderer()).items():
        tmp = out / (name + ".tmp")
        tmp.write_text(text)
        tmp.replace(out / name)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
