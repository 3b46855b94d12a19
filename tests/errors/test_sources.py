"""docs/errors.md against the messages the code can produce, read from the
source as it is written (sources.py says exactly what counts), in both
directions:

1. every message (and every fragment that fills one, every warning, every
   #error) in the generator, host_sim and firmware sources is catalogued:
   a row can print it;
2. every row of the catalogue is still in the source: some message or
   fragment of the code can print it (a row for a message the code lost
   fails).

This needs no built program, so it runs in seconds. test_catalogue.py
runs the real tools on the bad-input corpora as well.
"""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sources  # noqa: E402
from sources import HOLE, Found, catalogue_text, meets, trivial, within  # noqa: E402

# Rows printed by a library, not by our source: argparse words them.
EXTERNAL = {
    "argument cmd: invalid choice: '{cmd}' (choose from {list})",
    "the following arguments are required: {args}",
    "argument {option}: {reason}",  # argparse's other option errors (two options that exclude each other)
}


@pytest.fixture(scope="module")
def found() -> list[Found]:
    return sources.collect()


@pytest.fixture(scope="module")
def rows():
    return [(s, k, t, catalogue_text(t)) for s, k, t in sources.catalogue_rows()]


def _catalogued(f: Found, rows) -> bool:
    if f.kind == "build-stop":
        return any(k == "build-stop" and c == f.text for _, k, _, c in rows)
    if f.kind == "warning":
        return any(k == "warning" and meets(f.text, c) for _, k, _, c in rows)
    fits = meets if f.kind == "message" else within
    return any(k == "message" and fits(f.text, c) for _, k, _, c in rows)


def test_every_message_in_the_source_is_catalogued(found, rows):
    missing = sorted({f"{f.tool} {f.kind} {f.path}:{f.line}: {f.shown()}"
                      for f in found if not trivial(f.text) and not _catalogued(f, rows)})
    assert not missing, "not in docs/errors.md:\n  " + "\n  ".join(missing)


def test_every_catalogued_message_is_in_the_source(found, rows):
    msgs = [f.text for f in found if f.kind == "message" and not trivial(f.text)]
    frags = [f.text for f in found if f.kind == "fragment" and not trivial(f.text)]
    stops = {f.text for f in found if f.kind == "build-stop"}
    warns = [f.text for f in found if f.kind == "warning"]
    never = []
    for section, kind, tmpl, c in rows:
        if tmpl in EXTERNAL:
            continue
        if kind == "build-stop":
            ok = c in stops
        elif kind == "warning":
            ok = any(meets(w, c) for w in warns)
        else:
            ok = any(meets(m, c) for m in msgs) or any(within(x, c) for x in frags)
        if not ok:
            never.append(f"{section}: {tmpl}")
    assert not never, "catalogued but no source can print it:\n  " + "\n  ".join(never)


def test_external_rows_are_catalogued(rows):
    assert EXTERNAL <= {t for _, _, t, _ in rows}


def test_the_scanner_sees_every_kind_of_source(found):
    """The scan must not go blind: one known message of each way of
    writing one (a failing scan would make the two tests above vacuous)."""
    shown = {(f.tool, f.kind, f.shown()) for f in found}
    for want in [
        ("generator", "message", "duplicate class '{}' (first defined at line {})"),      # self.d.error f-string
        ("generator", "message", "input set '{}' is not defined{}"),                     # f-string + suggest()
        ("generator", "message", "the knowledge base has no robot description"),        # print(f"...: error: ...")
        ("generator", "warning", "output set '{}' of '{}' is not used by any rule"),     # d.warning
        ("host_sim", "message", "cannot open: {}"),                                      # hs_diag_error
        ("host_sim", "message", "duplicate <{}> in <{}>"),                               # fail() wrapper, hs_env.c
        ("host_sim", "message", "duplicate <robot>"),                                    # ERR() macro, hs_scenario.c
        ("host_sim", "message", "replay needs an input"),                                # cond ? "a" : "b"
        ("host_sim", "fragment", "29-bit identifier out of range"),                      # *why = "..."
        ("host_sim", "fragment", "{} is out of range [{}, {}] {}"),                      # snprintf(msg, ...)
        ("host_sim", "message", "--pool and --scheduler exclude each other"),         # raise FamilyError, robutt-sweep
        ("host_sim", "message", "no such simulator"),                                    # raise ...(f"{p}: error: ...")
        ("host_sim", "message", "argument {}: {} must be > 0"),                          # argparse.ArgumentTypeError
        ("host_sim", "message", "needs exactly one @@RUN@@"),                            # embed_workbench.py
        ("firmware", "build-stop", "RB_KB_MAX_OBJECTS exceeds what one envlink snapshot can carry (254)"),
        ("generator", "build-stop",
         "robutt_robot.h was generated for another rb_robot_t layout: rebuild it with this robutt-gen"),
    ]:
        assert want in shown, want
    assert sum(f.tool == "generator" for f in found) >= 100
    assert sum(f.tool == "host_sim" for f in found) >= 60


def test_scanner_follows_new_wrappers(tmp_path, monkeypatch):
    """A reporting function written tomorrow (a wrapper of a wrapper, a
    macro, a new reason variable) is followed without touching sources.py."""
    src = tmp_path / "new.c"
    src.write_text('''
#define WARN_AT(r, ...) report((r), __VA_ARGS__)
static void report(int r, const char *fmt, ...) { hs_diag_error("x", (unsigned)r, fmt, 1); }
static void outer(const char *what, int r) { WARN_AT(r, what); }
void use(void)
{
    const char *why = 0;
    report(1, "first %s message", "x");
    WARN_AT(2, "second " "message %u", 3u);
    outer("third message", 4);
    why = "a reason in a hole";
    fprintf(stderr, "%s: error: fourth message %d\\n", "robutt-sim", 5);
}
''')
    monkeypatch.setattr(sources, "ROOT", tmp_path)
    got = {(f.kind, f.shown()) for f in sources.c_messages([src], lambda _: "host_sim")}
    assert got == {("message", "first {} message"), ("message", "second message {}"),
                   ("message", "third message"), ("fragment", "a reason in a hole"),
                   ("message", "fourth message {}")}


@pytest.mark.parametrize("source,catalogue,fit", [
    ("cannot open: \0", "cannot open: {reason}", True),
    ("<\0>: \0 is out of range [0.001, 1] s", "<time_slice>: {v} is out of range [0.001, 1] s", True),
    ("<\0> takes no attribute '\0' (only 't')", "<{el}> takes no attribute '{attr}'", False),
    ("line is too long", "line is too long", True),
    ("line is too long", "line is too long!", False),
    ("\0 needs a value", "{option} needs a value", True),
    ("step \0: send failed", "step {n}: send failed (status {s})", False),
])
def test_meets(source, catalogue, fit):
    assert meets(source.replace("\0", HOLE), catalogue_text(catalogue)) is fit
