"""The error messages the code can produce, read from the source as it is
written (tests/errors/test_sources.py compares them with docs/errors.md in
both directions; `python tests/errors/sources.py` lists them).

What counts as a message, by tool:

- generator (generator/robutt_gen/*.py, read with `ast`): the third
  argument of every `X.error(file, line, MESSAGE)` call (Diagnostics;
  `X.warning(...)` likewise gives a warning), and
  the text after `: error: ` of every `print(...)` whose string says
  `: error: `. An f-string's `{...}` is a hole; `a + b` joins; `x if c
  else y` gives both; anything else (a name, a call) is a hole.
- host_sim and firmware C (host_sim/*.c, firmware/**/*.c and .h): the
  format argument of every call of a *reporting function*:
  `hs_diag_error(file, line, FORMAT, ...)`, and every function or macro
  that hands one of its own parameters (or `__VA_ARGS__`) on as that
  format, found by reading the source (today `fail()` in hs_env.c and
  `ERR()` in hs_scenario.c), to any depth. A format that is a literal, or
  `cond ? "a" : "b"`, counts; printf conversions (`%s`, `%u`, `%.*s`,
  `%" PRIu64 "`, ...) are holes. A message printed by hand
  (`fprintf(stderr, "%s: error: ...")`, `printf`, `fputs`) is the text
  after `: error: `.
- *fragments* (C): texts that fill a `%s` of a message: a literal (or
  `c ? "a" : "b"`) assigned to a variable or `*pointer` named why, msg or
  detail, and the format of `snprintf(NAME, ...)` into such a
  variable (hs_canlog.c's reasons, hs_env.c's number reasons).
- robutt-sweep and the page's build tool (host_sim/sweep/robutt_sweep/*.py,
  host_sim/tools/embed_workbench.py, read with `ast`): the text of every
  `raise SomeError(TEXT)`, the text after `: error: ` when it has one
  (`f"{path}: error: ..."`), else the whole text (the CLI prints it after
  `robutt-sweep: error: `). argparse prints an `ArgumentTypeError`'s text
  as `argument OPTION: TEXT`, so that is its message.
- build stops: the text of every `#error "..."` in host_sim/, firmware/
  and the generator's templates (a message the C compiler prints).

A message whose text is holes and punctuation only (`"%s"`, `"<%s>: %s"`)
says nothing by itself; its fragments are what is catalogued.
"""
from __future__ import annotations

import ast
import re
import sys
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HOLE = "\x00"
WHY_NAMES = ("why", "msg", "detail")  # not "reason": hs_app.c's is the output's <reason>
REPORTERS = {"hs_diag_error": 2}  # function -> index of its format argument


@dataclass(frozen=True)
class Found:
    tool: str   # generator | host_sim | firmware
    kind: str   # message | warning | fragment | build-stop
    path: str   # relative to the repository
    line: int
    text: str   # HOLE for every part that depends on the input

    def shown(self) -> str:
        return self.text.replace(HOLE, "{}")


def trivial(text: str) -> bool:
    """Holes and punctuation only: no word of its own."""
    return not re.search(r"[A-Za-z]{2}", text.replace(HOLE, ""))


# ---- Python -------------------------------------------------------------------

def _py_texts(node) -> list[str]:
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return [node.value]
    if isinstance(node, ast.JoinedStr):
        outs = [""]
        for part in node.values:
            alts = _py_texts(part) if isinstance(part, ast.Constant) else [HOLE]
            outs = [o + a for o in outs for a in alts]
        return outs
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add):
        return [a + b for a in _py_texts(node.left) for b in _py_texts(node.right)]
    if isinstance(node, ast.IfExp):
        return _py_texts(node.body) + _py_texts(node.orelse)
    return [HOLE]


def python_messages(paths) -> list[Found]:
    out = []
    for path in paths:
        rel = str(path.relative_to(ROOT))
        for node in ast.walk(ast.parse(path.read_text(), rel)):
            if not isinstance(node, ast.Call):
                continue
            f = node.func
            kind = "message"
            if isinstance(f, ast.Attribute) and f.attr in ("error", "warning") and len(node.args) == 3:
                texts = _py_texts(node.args[2])
                kind = "message" if f.attr == "error" else "warning"
            elif isinstance(f, ast.Name) and f.id == "print" and node.args:
                texts = [t.split(": error: ", 1)[1] for t in _py_texts(node.args[0]) if ": error: " in t]
            else:
                continue
            out += [Found("generator", kind, rel, node.lineno, t) for t in texts]
    return out


def raised_messages(paths) -> list[Found]:
    """robutt-sweep's and embed_workbench.py's messages: what they raise is what they print."""
    out = []
    for path in paths:
        rel = str(path.relative_to(ROOT))
        for node in ast.walk(ast.parse(path.read_text(), rel)):
            if not (isinstance(node, ast.Raise) and isinstance(node.exc, ast.Call) and node.exc.args):
                continue
            f = node.exc.func
            name = f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else ""
            if not name.endswith("Error"):
                continue
            for t in _py_texts(node.exc.args[0]):
                if name == "ArgumentTypeError":
                    t = f"argument {HOLE}: {t}"
                elif ": error: " in t:
                    t = t.split(": error: ", 1)[1]
                out.append(Found("host_sim", "message", rel, node.lineno, t))
    return out


# ---- C --------------------------------------------------------------------------

_TOKEN = re.compile(r'''
    (?P<comment>//[^\n]*|/\*.*?\*/)
  | (?P<pp>^[ \t]*\#(?:[^\n\\]|\\.)*)
  | (?P<str>"(?:[^"\\\n]|\\.)*")
  | (?P<chr>'(?:[^'\\\n]|\\.)*')
  | (?P<id>[A-Za-z_]\w*)
  | (?P<num>\d[\w.]*)
  | (?P<nl>\n)
  | (?P<p>\S)
''', re.S | re.M | re.X)
_CONV = re.compile(r"%(?:%|[-+ #0]*(?:\*|\d+)?(?:\.(?:\*|\d+))?(?:hh|h|ll|l|j|z|t|L)?[diouxXeEfFgGaAcsp])")
_ESC = {"n": "\n", "t": "\t", '"': '"', "'": "'", "\\": "\\", "?": "?"}


@dataclass
class Tok:
    kind: str
    text: str
    line: int


def _unquote(lit: str) -> str:
    return re.sub(r"\\(.)", lambda m: _ESC.get(m[1], m[1]), lit[1:-1])


def c_tokens(src: str) -> list[Tok]:
    """Tokens with adjacent string literals (and PRIxNN macros between them)
    joined into one `str` token whose PRI macros are `%d`."""
    toks, line = [], 1
    for m in _TOKEN.finditer(src):
        kind, text = m.lastgroup, m[0]
        if kind == "nl":
            line += 1
            continue
        start, line = line, line + m[0].count("\n")
        if kind not in ("comment", "pp"):
            if kind == "str":
                text = _unquote(text)
            if kind == "id" and re.fullmatch(r"PRI[diouxX]\w*", text) and toks and toks[-1].kind == "str":
                toks[-1].text += "%d"
            elif kind == "str" and toks and toks[-1].kind == "str":
                toks[-1].text += text
            else:
                toks.append(Tok(kind, text, start))
    return toks


def _args(toks, i):
    """toks[i] is '(': the argument token lists and the index after ')'."""
    depth, args, cur = 0, [], []
    for j in range(i, len(toks)):
        t = toks[j].text if toks[j].kind == "p" else None
        if t in ("(", "[", "{"):
            depth += 1
            if depth == 1:
                continue
        elif t in (")", "]", "}"):
            depth -= 1
            if depth == 0:
                args.append(cur)
                return args, j + 1
        elif t == "," and depth == 1:
            args.append(cur)
            cur = []
            continue
        cur.append(toks[j])
    return args, len(toks)


def _literals(arg) -> list[str] | None:
    """A format written as a literal or `cond ? "a" : "b"`; None otherwise."""
    if len(arg) == 1 and arg[0].kind == "str":
        return [arg[0].text]
    if "?" in [t.text for t in arg]:
        q = [t.text for t in arg].index("?")
        rest = arg[q + 1:]
        colon = [k for k, t in enumerate(rest) if t.text == ":"]
        if colon and len(rest[:colon[0]]) == 1 and rest[0].kind == "str" and \
                len(rest[colon[0] + 1:]) == 1 and rest[-1].kind == "str":
            return [rest[0].text, rest[-1].text]
    return None


def _holes(fmt: str) -> str:
    return _CONV.sub(lambda m: "%" if m[0] == "%%" else HOLE, fmt)


def _macro_defs(src: str):
    """(#define NAME(params) body) with continuation lines joined."""
    joined = re.sub(r"\\\n", " ", src)
    for m in re.finditer(r"^[ \t]*#[ \t]*define[ \t]+(\w+)\(([^)]*)\)(.*)$", joined, re.M):
        yield m[1], [p.strip() for p in m[2].split(",")], m[3]


def _functions(toks):
    """(name, [parameter names], body tokens) of every function definition."""
    depth, i = 0, 0
    while i < len(toks):
        t = toks[i]
        if t.kind == "p" and t.text == "{":
            depth += 1
        elif t.kind == "p" and t.text == "}":
            depth -= 1
        elif depth == 0 and t.kind == "id" and i + 1 < len(toks) and toks[i + 1].text == "(":
            args, j = _args(toks, i + 1)
            if j < len(toks) and toks[j].text == "{":
                params = [a[-1].text for a in args if a and a[-1].kind == "id"]
                body_end, d = j, 0
                for body_end in range(j, len(toks)):
                    d += {"{": 1, "}": -1}.get(toks[body_end].text, 0) if toks[body_end].kind == "p" else 0
                    if d == 0:
                        break
                yield t.text, params, toks[j:body_end + 1]
                i = body_end + 1
                continue
        i += 1


def reporters(files) -> dict[str, int]:
    """hs_diag_error and every wrapper that forwards its format (to any depth)."""
    found = dict(REPORTERS)
    parsed = [(p, p.read_text()) for p in files]
    toks = {p: c_tokens(s) for p, s in parsed}
    for _ in range(8):  # wrappers of wrappers: a few rounds reach the fixed point
        before = dict(found)
        for p, src in parsed:
            for name, params, body in _macro_defs(src):
                btoks = c_tokens(body)
                for i, t in enumerate(btoks):
                    if t.kind == "id" and t.text in found and i + 1 < len(btoks) and btoks[i + 1].text == "(":
                        args, _ = _args(btoks, i + 1)
                        k = found[t.text]
                        arg = "".join(x.text for x in args[k]) if len(args) > k else ""
                        arg = arg.strip("()")
                        if arg == "__VA_ARGS__":
                            found.setdefault(name, len([x for x in params if x != "..."]))
                        elif arg in params:
                            found.setdefault(name, params.index(arg))
            for name, params, body in _functions(toks[p]):
                for i, t in enumerate(body):
                    if t.kind == "id" and t.text in found and i + 1 < len(body) and body[i + 1].text == "(":
                        args, _ = _args(body, i + 1)
                        k = found[t.text]
                        if len(args) > k and len(args[k]) == 1 and args[k][0].text in params:
                            found.setdefault(name, params.index(args[k][0].text))
        if found == before:
            break
    return found


def c_messages(files, tool_of) -> list[Found]:
    files = list(files)
    calls = reporters(files)
    out = []
    for path in files:
        rel = str(path.relative_to(ROOT))
        src = path.read_text()
        toks = c_tokens(src)
        for name, _params, body in _macro_defs(src):  # calls inside a macro's body (NEED() in main.c)
            line = src[:src.find(f"define {name}(")].count("\n") + 1
            toks += [Tok(t.kind, t.text, line) for t in c_tokens(body)] + [Tok("p", ";", line)]
        for i, t in enumerate(toks):
            nxt = toks[i + 1].text if i + 1 < len(toks) else ""
            if t.kind == "id" and t.text in calls and nxt == "(":
                if i > 0 and toks[i - 1].kind == "id" and toks[i - 1].text not in ("return", "else"):
                    continue  # the definition or declaration, not a call
                args, _ = _args(toks, i + 1)
                k = calls[t.text]
                lits = _literals(args[k]) if len(args) > k else None
                out += [Found(tool_of(rel), "message", rel, t.line, _holes(x)) for x in lits or []]
            elif t.kind == "id" and t.text in WHY_NAMES and nxt == "=" and \
                    (i + 2 >= len(toks) or toks[i + 2].text != "="):
                end = next((j for j in range(i + 2, len(toks)) if toks[j].text in (";", ",", ")")), len(toks))
                lits = _literals(toks[i + 2:end])
                out += [Found(tool_of(rel), "fragment", rel, t.line, _holes(x)) for x in lits or []]
            elif t.kind == "id" and t.text in ("fprintf", "printf", "fputs") and nxt == "(":
                # a message printed by hand: the text after `: error: `
                args, _ = _args(toks, i + 1)
                for arg in args:
                    for x in _literals(arg) or []:
                        if ": error: " in x:
                            out.append(Found(tool_of(rel), "message", rel, t.line, _holes(x.split(": error: ", 1)[1]).rstrip("\n")))
            if t.kind == "id" and t.text == "snprintf" and nxt == "(":
                args, _ = _args(toks, i + 1)
                if len(args) > 2 and len(args[0]) == 1 and args[0][0].text in WHY_NAMES:
                    lits = _literals(args[2])
                    out += [Found(tool_of(rel), "fragment", rel, t.line, _holes(x)) for x in lits or []]
    return out


def build_stops(paths, tool_of) -> list[Found]:
    out = []
    for path in paths:
        rel = str(path.relative_to(ROOT))
        for n, line in enumerate(path.read_text().splitlines(), 1):
            m = re.match(r'\s*#\s*error\s+"(.*)"\s*$', line)
            if m:
                out.append(Found(tool_of(rel), "build-stop", rel, n, _unquote('"' + m[1] + '"')))
    return out


def _tool(rel: str) -> str:
    return "host_sim" if rel.startswith("host_sim/") else "generator" if rel.startswith("generator/") else "firmware"


def c_files() -> list[Path]:
    return sorted((ROOT / "host_sim").glob("*.c")) + sorted((ROOT / "firmware").rglob("*.[ch]"))


def collect() -> list[Found]:
    py = sorted((ROOT / "generator" / "robutt_gen").glob("*.py"))
    templates = sorted((ROOT / "generator" / "robutt_gen" / "templates").glob("*.j2"))
    headers = sorted((ROOT / "host_sim").glob("*.h"))
    raising = sorted((ROOT / "host_sim" / "sweep" / "robutt_sweep").glob("*.py")) + \
        [ROOT / "host_sim" / "tools" / "embed_workbench.py"]
    return (python_messages(py) + raised_messages(raising) + c_messages(c_files(), _tool)
            + build_stops(c_files() + headers + templates, _tool))


# ---- matching a source text against a catalogue template ------------------------
#
# A source hole stands for any text, so it may cover words of the row (the
# source's `{what} {name} {v} is outside [0, 1]` prints the row's `trigger
# threshold {v} is outside [0, 1]`). A row's `{...}` says "any text", which
# only a hole of the source can print: a row `[{lo}, {hi}]` is not matched
# by a source that always prints `[0, 1]`, and the other way round a row
# with words the source does not print is not matched either.

@lru_cache(maxsize=None)
def _regex(text: str, whole: bool) -> re.Pattern:
    body = "".join("(?s:.*?)" if ch == HOLE else re.escape(ch) for ch in text)
    return re.compile(body + r"\Z" if whole else body, re.S)


def meets(source: str, catalogue: str) -> bool:
    """The catalogue row (HOLE for its `{...}`) describes the source's message."""
    return _regex(source, True).match(catalogue) is not None


def within(fragment: str, catalogue: str) -> bool:
    """The fragment can stand inside a message of the catalogue row."""
    return _regex(fragment, False).search(catalogue) is not None


def catalogue_text(template: str) -> str:
    """docs/errors.md's `{name}` placeholders as holes."""
    return re.sub(r"\{[^}]*\}", HOLE, template)


CATALOGUE = ROOT / "docs" / "errors.md"
TABLES = {"| message | cause | fix |": "message", "| warning | cause | fix |": "warning",
          "| build stop | cause | fix |": "build-stop"}


def catalogue_rows(path: Path = CATALOGUE) -> list[tuple[str, str, str]]:
    """(section, kind, template) of every row of the catalogue's tables:
    `| message | cause | fix |` (what a tool prints after `error: `),
    `| warning | cause | fix |` (after `warning: `) and `| build stop |
    cause | fix |` (a C compiler's `#error`)."""
    rows, section, kind = [], "", None
    for line in path.read_text().splitlines():
        if line.startswith("## "):
            section, kind = line[3:].strip(), None
        elif line in TABLES:
            kind = TABLES[line]
        elif kind and line.startswith("| `"):
            rows.append((section, kind, line.split("`")[1]))
        elif not line.startswith("|"):
            kind = None
    return rows


if __name__ == "__main__":
    for f in collect():
        print(f"{f.tool}\t{f.kind}\t{f.path}:{f.line}\t{f.shown()}", file=sys.stdout)
