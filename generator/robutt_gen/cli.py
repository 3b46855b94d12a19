"""robutt-gen: the knowledge compiler's command line.

Exit codes: 0 ok, 1 usage or I/O trouble, 2 errors in the knowledge base
(all of them printed, nothing written).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from . import FORMAT_VERSION, bounds, compile as lower_mod, pipeline
from .diag import Diagnostics, KbError


def _fail(diags: Diagnostics, err: KbError) -> int:
    for d in sorted(diags.items):
        print(d, file=sys.stderr)
    n = len(err.diags)
    print(f"robutt-gen: {n} error{'s' if n != 1 else ''}; nothing written", file=sys.stderr)
    return 2


def _load(kb_dir):
    """Stages 1-4 for a command: (kb, robot, fingerprint, diagnostics), or
    the exit code 2 after every error was printed."""
    diags = Diagnostics()
    try:
        kb, robot, fp = pipeline.load(Path(kb_dir), diags)
    except KbError as e:
        return _fail(diags, e)
    return kb, robot, fp, diags


def cmd_check(args) -> int:
    loaded = _load(args.kb)
    if isinstance(loaded, int):
        return loaded
    kb, _robot, fp, diags = loaded
    diags.print_warnings()
    nrules = sum(len(b.rules) for b in kb.behaviours)
    print(f"{args.kb}: ok: {len(kb.inputs)} inputs, {len(kb.outputs)} outputs, "
          f"{len(kb.behaviours)} behaviours, {nrules} rules; fingerprint {fp[:16]}")
    return 0


def report(kb, tables, fp, elapsed, robot=None) -> str:
    lines = [f"knowledge base '{kb.name}', fingerprint {fp}", f"table format {FORMAT_VERSION}",
             f"compile time: {elapsed * 1000:.1f} ms", "", "table bytes:"]
    tb = lower_mod.table_bytes(tables)
    for k in sorted(tb):
        lines.append(f"  {k:<12} {tb[k]:>7}")
    lines.append(f"  {'total':<12} {sum(tb.values()):>7}")
    lines.append("")
    lines.append("membership tables (entries, step, worst |table - exact|):")
    for m, iv in zip(tables.mfs, [tables.invars[m['var']] for m in tables.mfs]):
        step = (1 << iv["shift"]) / 16.0
        lines.append(f"  {m['name']:<24} {m['n']:>5}  {step:>8g}  {tables.mf_error[m['name']]:.3e}")
    lines.append("")
    lines.append(f"degree error bound: {bounds.degree_error(tables):.3e}")
    lines.append("output error bound (fixed point vs. float reference):")
    per_output = bounds.output_bounds(kb, tables)  # walks every program: once, not per output
    for v in kb.outputs:
        b = per_output[v.name]
        span = v.hi - v.lo
        lines.append(f"  {v.name:<10} {b:.4f} {v.unit}  ({100 * b / span:.3f} % of range)")
    if robot is not None:
        from . import busload
        lines.append("")
        lines.extend(busload.report_lines(robot))
    return "\n".join(lines)


def cmd_build(args) -> int:
    diags = Diagnostics()
    t0 = time.perf_counter()
    try:
        kb, tables, fp, files = pipeline.build(Path(args.kb), Path(args.output), diags)
    except KbError as e:
        return _fail(diags, e)
    elapsed = time.perf_counter() - t0
    diags.print_warnings()
    if args.report:
        print(report(kb, tables, fp, elapsed, pipeline.load(Path(args.kb), Diagnostics())[1]))
    else:
        print(f"robutt-gen: wrote {', '.join(sorted(files))} to {args.output}")
    return 0


def cmd_pack(args) -> int:
    """The knowledge image (docs/knowledge-image.md), written atomically."""
    from . import writer
    loaded = _load(args.kb)
    if isinstance(loaded, int):
        return loaded
    kb, robot, fp, diags = loaded
    try:
        data = pipeline.pack_image(kb, robot, fp, diags)
    except KbError as e:
        return _fail(diags, e)
    diags.print_warnings()
    out = Path(args.output)
    writer.write_all(out.parent if str(out.parent) else Path("."), {out.name: data})
    print(f"robutt-gen: wrote {out}: {len(data)} bytes, knowledge base '{kb.name}', fingerprint {fp[:16]}")
    return 0


def cmd_eval(args) -> int:
    from . import envfile, outxml, reference
    loaded = _load(args.kb)
    if isinstance(loaded, int):
        return loaded
    kb = loaded[0]
    ediags = Diagnostics()
    objs = envfile.read_env(Path(args.env), kb.classes, ediags, kb.max_objects)
    if ediags.errors:
        for d in sorted(ediags.items):
            print(d, file=sys.stderr)
        return 2
    ev = reference.Evaluator(kb)
    res = ev.evaluate(objs)
    explain = ev.explain_cells(objs) if args.explain else None
    sys.stdout.write(outxml.to_xml(kb, res, explain, objs))
    return 0


def cmd_export_dbc(args) -> int:
    """The robot's CANopen frames as a DBC file, for decoding candump logs."""
    from . import dbc, writer
    loaded = _load(args.kb)  # the whole base must be valid
    if isinstance(loaded, int):
        return loaded
    rob = loaded[1]
    if rob is None:
        print(f"{args.kb}/kb.xml: error: the knowledge base has no robot description", file=sys.stderr)
        return 2
    text = dbc.export_dbc(rob)
    if args.output in (None, "-"):
        sys.stdout.write(text)
    else:
        out = Path(args.output)
        writer.write_all(out.parent if str(out.parent) else Path("."), {out.name: text})
    return 0


def cmd_plot(args) -> int:
    from . import plot
    loaded = _load(args.kb)
    if isinstance(loaded, int):
        return loaded
    for p in plot.plot_kb(loaded[0], Path(args.output)):
        print(p)
    return 0


COMMANDS = {}


# Modules that add subcommands through register(); each is optional so the
# compiler keeps working while one of them is being written.
PLUGINS = ("fll", "upload", "workbench")


def _load_plugins():
    import importlib
    for name in PLUGINS:
        try:
            mod = importlib.import_module(f"robutt_gen.{name}")
        except ImportError:
            continue
        hook = getattr(mod, "register_cli", None)
        if hook is not None:
            hook(register)


def main(argv=None) -> int:
    _load_plugins()
    ap = argparse.ArgumentParser(prog="robutt-gen", description="Robutt knowledge compiler")
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("check", help="validate a knowledge base")
    p.add_argument("kb")
    p.set_defaults(fn=cmd_check)
    p = sub.add_parser("build", help="compile a knowledge base to C tables")
    p.add_argument("kb")
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--report", action="store_true", help="table bytes and error bounds")
    p.set_defaults(fn=cmd_build)
    p = sub.add_parser("pack", help="compile a knowledge base to a binary image (.rbk)")
    p.add_argument("kb")
    p.add_argument("-o", "--output", required=True)
    p.set_defaults(fn=cmd_pack)
    p = sub.add_parser("eval", help="float reference evaluation of one environment file")
    p.add_argument("kb")
    p.add_argument("env")
    p.add_argument("--explain", action="store_true",
                   help="add the map cells above 0 (with the object that gave each degree) and each rule's alpha")
    p.set_defaults(fn=cmd_eval)
    p = sub.add_parser("export-dbc", help="write the robot's CANopen frames as a DBC file")
    p.add_argument("kb")
    p.add_argument("-o", "--output", default="-")
    p.set_defaults(fn=cmd_export_dbc)
    p = sub.add_parser("plot", help="draw every variable's membership functions (PNG)")
    p.add_argument("kb")
    p.add_argument("-o", "--output", required=True)
    p.set_defaults(fn=cmd_plot)
    for name, (help_text, setup) in sorted(COMMANDS.items()):
        setup(sub.add_parser(name, help=help_text))
    args = ap.parse_args(argv)
    from .writer import WriteError
    try:
        return args.fn(args)
    except WriteError as exc:
        print(f"{exc.path}: error: cannot write: {exc.reason}", file=sys.stderr)
        return 1
    except OSError as exc:
        print(f"robutt-gen: {exc}", file=sys.stderr)
        return 1


def register(name, help_text, setup):
    """Other modules add subcommands here (export-fll, export-dbc)."""
    COMMANDS[name] = (help_text, setup)
