"""cli_families.py - the families of a `run` from the command line.

    --family clutter --count 1000            one family
    --family clutter:1000 --family gap:200   several, each with its count
    -p spacing_min=600                       to every family that has it...
    -p clutter.spacing_min=600               ... or to one
"""
from __future__ import annotations

from .families import family
from .familyfile import read as read_family_file
from .params import FamilyError, parse_assignments


def _split_families(items: list[str], default_count: int) -> list[tuple[str, int]]:
    out = []
    for it in items:
        name, sep, count = it.partition(":")
        n = default_count
        if sep:
            if not count.isdigit() or int(count) < 1:
                raise FamilyError(f"--family '{it}': the count after ':' must be a whole number >= 1")
            n = int(count)
        family(name)
        if any(name == f for f, _ in out):
            raise FamilyError(f"--family {name} is given twice")
        out.append((name, n))
    return out


def plan_families(args) -> list[tuple[str, int, dict]]:
    file_name, file_params = (None, {})
    if args.family_file is not None:
        file_name, file_params = read_family_file(args.family_file)
    items = list(args.family) if args.family else ([file_name] if file_name else [])
    if not items:
        raise FamilyError("no family: give --family NAME or a family file with family = NAME")
    fams = _split_families(items, args.count)
    given = parse_assignments(args.param)
    out = []
    for name, n in fams:
        fam = family(name)
        params = dict(file_params) if name == file_name else {}
        for k, v in given.items():
            target, dot, pname = k.rpartition(".")
            if dot and target == name:
                params[pname] = v
            elif not dot and (pname in fam.params or len(fams) == 1):
                params[pname] = v
        fam.resolve(params)
        out.append((name, n, params))
    for k in given:
        target, dot, _ = k.rpartition(".")
        if dot and target not in dict(fams):
            raise FamilyError(f"parameter '{k}': {target} is not one of the families given")
    unused = [k for k in given if "." not in k and not any(k in family(f).params for f, _ in fams)]
    if unused:
        raise FamilyError(f"parameter '{unused[0]}' belongs to none of the families given")
    return out
