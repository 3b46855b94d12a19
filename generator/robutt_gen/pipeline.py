"""The generator's stages wired together: parse -> validate -> model ->
checks -> lower -> render -> atomic write."""
from __future__ import annotations

from pathlib import Path

from . import FORMAT_VERSION, checks, compile as lower_mod, image, model, render, writer, xmlio
from .diag import Diagnostics, KbError


def _robot_module():
    try:
        from . import robot  # written alongside the motion/CANopen work
    except ImportError:
        return None
    return robot


def load(kb_dir: Path, diags: Diagnostics):
    """Stages 1-4. Returns (kb, robot, fingerprint); raises KbError on errors."""
    kb_dir = Path(kb_dir)
    if not (kb_dir / "kb.xml").is_file():
        diags.error(str(kb_dir / "kb.xml"), 0, "no kb.xml: a knowledge base is a folder with a kb.xml manifest")
        diags.raise_if_errors()
    kb = model.build(kb_dir, diags)
    robot = None
    extra = []
    if kb is not None:
        checks.check(kb, diags)
        if kb.robot_file is not None:
            rpath = kb_dir / kb.robot_file
            rm = _robot_module()
            if rm is not None:
                robot = rm.load_robot(kb_dir, diags, kb.robot_file, classes=kb.classes)
            root = xmlio.parse(rpath, Diagnostics(), str(rpath)) if rpath.is_file() else None
            if root is not None:
                extra.append((rpath.name, root))
    diags.raise_if_errors()
    fp = lower_mod.fingerprint(kb, extra)
    return kb, robot, fp


def render_all(kb, robot, fp, diags=None):
    """Stage 5: pure. Returns ({file name: text}, tables); KbError (with
    the errors in diags) if the tables do not fit the image format."""
    tables = lower_mod.lower(kb, fp)
    common = dict(kb_name=kb.name, fingerprint=fp, format_version=FORMAT_VERSION)
    rnd = render.make_renderer(common)
    files = render.render_kb(tables, kb, rnd)
    rm = _robot_module()
    if robot is not None and rm is not None:
        files.update(rm.render_robot(robot, rnd))
    files.update(image.c_array(pack_image(kb, robot, fp, diags if diags is not None else Diagnostics(), tables), fp))
    return files, tables


def pack_image(kb, robot, fp, diags: Diagnostics, tables=None) -> bytes:
    """Stage 5c: the knowledge image (image.py); KbError with the errors
    in diags."""
    if tables is None:
        tables = lower_mod.lower(kb, fp)
    rm = _robot_module()
    lowered = rm.lower(robot) if robot is not None and rm is not None else None
    return image.pack(tables, kb, lowered, fp, diags)


def build(kb_dir: Path, out_dir: Path, diags: Diagnostics):
    kb, robot, fp = load(kb_dir, diags)
    files, tables = render_all(kb, robot, fp, diags)
    writer.write_all(Path(out_dir), files)
    return kb, tables, fp, files


__all__ = ["load", "render_all", "pack_image", "build", "KbError"]
