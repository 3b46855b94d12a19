"""Stage 1 and 2: safe XML parsing with line numbers, then XSD validation.

The parser never resolves entities, never loads a DTD and never touches the
network. Any DOCTYPE is refused outright, which stops billion-laughs and XXE
files before a single entity is expanded.
"""
from __future__ import annotations

import errno
import math
import os
import stat
from pathlib import Path

from lxml import etree

from .diag import Diagnostics

SCHEMA_DIR = Path(__file__).resolve().parent.parent.parent / "knowledge" / "schema"
MAX_FILE_BYTES = 4 * 1024 * 1024  # a knowledge file larger than this is a mistake


def _parser() -> etree.XMLParser:
    return etree.XMLParser(
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        dtd_validation=False,
        huge_tree=False,
        remove_comments=True,
        remove_pis=True,
    )


def _doctype_line(data: bytes) -> int:
    """Line of a DOCTYPE in the prolog (before the root element), else 0.

    Checked on the bytes before libxml2 sees them, so that not even the
    internal subset of a billion-laughs file is parsed."""
    i, n = 0, len(data)
    if data.startswith(b"\xef\xbb\xbf"):
        i = 3
    for _ in range(n):  # every pass consumes at least one byte
        while i < n and data[i:i + 1] in (b" ", b"\t", b"\r", b"\n"):
            i += 1
        if data.startswith(b"<?", i):
            end = b"?>"
        elif data.startswith(b"<!--", i):
            end = b"-->"
        elif data.startswith(b"<!DOCTYPE", i):
            return data.count(b"\n", 0, i) + 1
        else:
            return 0
        j = data.find(end, i)
        if j < 0:
            return 0
        i = j + len(end)
    return 0


def read_regular(path: Path, diags: Diagnostics, name: str) -> bytes | None:
    """The bytes of a regular file of at most MAX_FILE_BYTES, or None with
    an error. A folder, a device (/dev/zero never ends) or a FIFO (it would
    block until a writer comes) is refused before it is opened, and the read
    itself stops one byte past the limit, so no input can exhaust memory."""
    try:
        st = os.stat(path)
        if stat.S_ISDIR(st.st_mode):
            diags.error(name, 0, f"cannot read file: {os.strerror(errno.EISDIR)}")
            return None
        if not stat.S_ISREG(st.st_mode):
            diags.error(name, 0, "cannot read file: not a regular file (a device, FIFO or socket)")
            return None
        if st.st_size > MAX_FILE_BYTES:
            diags.error(name, 0, f"file is {st.st_size} bytes; the limit is {MAX_FILE_BYTES}")
            return None
        with open(path, "rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        diags.error(name, 0, f"cannot read file: {exc.strerror or exc}")
        return None
    if len(data) > MAX_FILE_BYTES:
        diags.error(name, 0, f"file is {max(st.st_size, len(data))} bytes; the limit is {MAX_FILE_BYTES}")
        return None
    return data


def parse(path: Path, diags: Diagnostics, display: str | None = None):
    """Parse one file; returns the root element or None (errors recorded)."""
    name = display or str(path)
    data = read_regular(Path(path), diags, name)
    if data is None:
        return None
    dt = _doctype_line(data)
    if dt:
        diags.error(name, dt, "DOCTYPE is not allowed: knowledge files never use DTDs or entities")
        return None
    try:
        tree = etree.fromstring(data, _parser(), base_url=None)
    except etree.XMLSyntaxError as exc:
        line = exc.lineno or 0
        msg = exc.msg or "malformed XML"
        if "Entity" in msg or "entity" in msg:
            msg = f"entities are not allowed ({msg})"
        diags.error(name, line, f"malformed XML: {msg}")
        return None
    docinfo = tree.getroottree().docinfo
    if docinfo.doctype or docinfo.internalDTD is not None:
        at = data.find(b"<!DOCTYPE")
        line = data.count(b"\n", 0, at) + 1 if at >= 0 else 1
        diags.error(name, line, "DOCTYPE is not allowed: knowledge files never use DTDs or entities")
        return None
    return tree


_schemas: dict[str, etree.XMLSchema] = {}


def schema(name: str) -> etree.XMLSchema:
    if name not in _schemas:
        path = SCHEMA_DIR / name
        doc = etree.parse(str(path), _parser())
        _schemas[name] = etree.XMLSchema(doc)
    return _schemas[name]


def validate(root, schema_name: str, diags: Diagnostics, display: str) -> bool:
    """Validate a parsed root against knowledge/schema/<schema_name>."""
    sch = schema(schema_name)
    if sch.validate(root.getroottree()):
        return True
    for err in sch.error_log:
        msg = err.message
        # lxml prefixes messages with "Element 'x': " - keep it, it names the element.
        diags.error(display, err.line, f"schema: {msg}")
    return False


def number(text: str | None, diags: Diagnostics, display: str, line: int, what: str) -> float | None:
    """A finite decimal number, or None with an error recorded."""
    if text is None or not text.strip():
        diags.error(display, line, f"{what}: expected a number, found nothing")
        return None
    t = text.strip()
    try:
        v = float(t)
    except ValueError:
        diags.error(display, line, f"{what}: '{t}' is not a number")
        return None
    if not math.isfinite(v) or t.lower() in ("inf", "nan", "+inf", "-inf", "infinity"):
        diags.error(display, line, f"{what}: '{t}' is not a finite number")
        return None
    return v
