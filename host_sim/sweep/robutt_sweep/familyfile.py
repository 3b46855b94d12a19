"""familyfile.py - a small family file: the family and its parameters.

    # clutter, denser than the default
    family = "clutter"
    [params]
    count_min = 15
    spacing_min = 600

TOML (tomllib, standard library). Command-line --param values override it.
"""
from __future__ import annotations

import tomllib
from pathlib import Path

from .params import FamilyError


def read(path: Path) -> tuple[str | None, dict]:
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as e:
        raise FamilyError(f"{path}: error: cannot read: {e.strerror}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise FamilyError(f"{path}: error: not a family file: {str(e).splitlines()[0]}") from None
    unknown = sorted(set(data) - {"family", "params"})
    if unknown:
        raise FamilyError(f"{path}: error: unknown key '{unknown[0]}' (known: family, params)")
    name = data.get("family")
    params = data.get("params", {})
    if name is not None and not isinstance(name, str):
        raise FamilyError(f"{path}: error: family must be a string")
    if not isinstance(params, dict):
        raise FamilyError(f"{path}: error: params must be a table")
    return name, params
