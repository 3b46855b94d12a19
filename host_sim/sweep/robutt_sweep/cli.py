"""cli.py - the robutt-sweep command (docs/sweep.md).

    robutt-sweep families [NAME]                 list the families and their parameters
    robutt-sweep generate --family NAME --seed S --index I [-p K=V]... [--family-file F] [-o FILE]
    robutt-sweep run KB_DIR --family NAME --count N --seed S [--workers W | --scheduler ADDR] --out DIR
    robutt-sweep compare DIR_A DIR_B [--out DIR]

Exit status: 0 done, 1 a sweep whose rows do not match its fields, 2 bad input
(one line `robutt-sweep: error: ...`), 130 interrupted (the rows done are kept).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .families import FAMILIES, family
from .familyfile import read as read_family_file
from .params import FamilyError, parse_assignments


class _Parser(argparse.ArgumentParser):
    def error(self, message):          # one line and exit 2, like every other error
        raise FamilyError(message)


def add_family_args(p: argparse.ArgumentParser, several: bool = False) -> None:
    if several:
        p.add_argument("--family", action="append", metavar="NAME[:COUNT]",
                       help="a family, with its own count after ':' (repeatable; or from --family-file)")
    else:
        p.add_argument("--family", help="family name (or from --family-file)")
    p.add_argument("--family-file", type=Path, help="TOML file: family = NAME, [params] K = V")
    p.add_argument("-p", "--param", action="append", default=[], metavar="NAME=VALUE",
                   help="a family parameter, FAMILY.NAME=VALUE for one of several (repeatable; "
                        "overrides the family file)")
    p.add_argument("--seed", type=int, required=True)


def family_and_params(args) -> tuple[str, dict]:
    name, params = (None, {})
    if args.family_file is not None:
        name, params = read_family_file(args.family_file)
    if args.family:
        name = args.family
    if name is None:
        raise FamilyError("no family: give --family NAME or a family file with family = NAME")
    params = {**params, **parse_assignments(args.param)}
    family(name).resolve(params)      # check every value now, before any work
    return name, params


def cmd_families(args) -> int:
    names = [args.name] if args.name else list(FAMILIES)
    for n in names:
        f = family(n)
        print(f"{f.name}: {f.doc}")
        for k, s in f.params.items():
            print(f"  {k:14} {s.default:>8g}  {s.doc}")
    return 0


def cmd_generate(args) -> int:
    name, params = family_and_params(args)
    text = FAMILIES[name].generate(args.seed, args.index, params)
    if args.output in (None, "-"):
        sys.stdout.write(text)
    else:
        from .files import write_atomic
        write_atomic(Path(args.output), text)
    return 0


def build_parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="robutt-sweep", description="seeded scenario families and sweeps of robutt-sim")
    sub = ap.add_subparsers(dest="cmd", required=True, parser_class=_Parser)
    p = sub.add_parser("families", help="list the families and their parameters")
    p.add_argument("name", nargs="?")
    p.set_defaults(func=cmd_families)
    p = sub.add_parser("generate", help="write one field of a family")
    add_family_args(p)
    p.add_argument("--index", type=int, required=True)
    p.add_argument("-o", "--output", help="scenario file to write (default: stdout)")
    p.set_defaults(func=cmd_generate)
    from .run_cli import add_run_parsers
    add_run_parsers(sub)
    return ap


def main(argv=None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return args.func(args)
    except FamilyError as e:
        msg = str(e)
        print(msg if ": error: " in msg else f"robutt-sweep: error: {msg}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
