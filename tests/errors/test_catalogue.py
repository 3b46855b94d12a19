"""The bad-input catalogue (docs/errors.md) against the real tools.

1. Every message the tools print on the bad-input corpora (collect.py) is
   catalogued: it matches a row of one of the catalogue's tables.
2. Every catalogued message can really be produced: each row is matched by
   at least one message printed on the corpora.
3. Bad input never crashes a tool (no Python traceback, no sanitizer
   report, no signal), and gives the documented exit code: 2 for bad
   knowledge, environment and scenario input.

ROBUTT_SIM (set by `make test-errors`) is the ASan + UBSan robutt-sim.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import collect  # noqa: E402
import sources  # noqa: E402

CATALOGUE = collect.ROOT / "docs" / "errors.md"


def templates() -> list[tuple[str, str, re.Pattern]]:
    """(section, template, regex) of every row of a `| message | cause | fix |` table."""
    rows = []
    for section, kind, tmpl in sources.catalogue_rows(CATALOGUE):
        if kind == "message":
            parts = re.split(r"\{[^}]*\}", tmpl)
            rows.append((section, tmpl, re.compile(".+?".join(re.escape(p) for p in parts) + r"\Z", re.S)))
    return rows


@pytest.fixture(scope="module")
def produced(tmp_path_factory):
    if not collect.sim_path().exists():
        pytest.fail(f"{collect.sim_path()} is not built: run `make host`")
    return collect.collect(tmp_path_factory.mktemp("errors"))


def test_catalogue_parses():
    rows = templates()
    assert len(rows) >= 100
    # a message may repeat across sections (malformed XML, cannot open, ...), never within one
    for sec in {s for s, _, _ in rows}:
        ts = [t for s, t, _ in rows if s == sec]
        assert len(ts) == len(set(ts)), sec


def test_no_crash_and_exit_codes(produced):
    crashes = [p for p in produced if p.message.startswith("<<crash>>")]
    assert not crashes, crashes[0]
    for p in produced:
        if p.area in ("knowledge", "environment", "scenario"):
            assert p.exit == 2, p
        if p.area == "kbimage":  # a bad --kb: exit 2, but --html's usage error 1
            assert p.exit == (1 if p.source == "html" else 2), p


def test_every_produced_message_is_catalogued(produced):
    rows = templates()
    missing = sorted({p.message for p in produced if not any(rx.match(p.message) for _, _, rx in rows)})
    assert not missing, "not in docs/errors.md:\n  " + "\n  ".join(missing)


# Rows no bad input can reach: test_sources.py still checks that the code
# prints each of them. Every entry says why there is no case.
# robutt-sim's maxima (mk/50-host.mk HOST_MAXIMA) are above every count a
# base of the project reaches, and a count of an image cannot be raised in
# place (its sections would overlap: RB_ERR_IMG_RANGE comes first); each
# refusal is met by tests/kbimage (the maxima test, by rb_engine_check_max
# on tables one above, and by engine drivers with the board's maxima), and
# max_objects, a parameter, is met here (case "max objects").
ROBUTT_SIM_MAXIMA = "robutt-sim's maxima are above every base's counts (tests/kbimage refuses each)"

NO_CASE = {
    "file is too large": "an environment file past 2 GiB (INT32_MAX)",
    ("the knowledge base has no object class 'target' for the goal: "
     "name the goal with <goal object=\"...\" task=\"...\"/>"):
        "robutt-sim's tables are MARMOT's, which has the class (tests/host_sim/test_scenario.c checks the text "
        "with a KB without it)",
    "cannot read the robot description: {detail}": "robot.xsd lets no such file through (a generator bug)",
    "no such CAN interface: {reason}": "needs a kernel with AF_CAN (this machine has none)",
    "cannot bind: {reason}": "needs a kernel with AF_CAN",
    "start-up did not complete within {t} ms": "the simulated drives always boot or fault first",
    "the knowledge tables fail their self-check": "only tables from a broken generator",
    "step {n}: snapshot cannot be encoded (status {s})": "emit-env on a bus (AF_CAN)",
    "step {n}: send failed (status {s})": "emit-env on a bus (AF_CAN)",
    "loop {n}: snapshot does not fit the text buffer": "the scenario bounds keep a snapshot inside it",
    "field {key} came back twice": "a sweep's cluster that returns a field twice (a scheduler bug)",
    "rows do not match the fields: {n} missing, {m} unexpected": "a sweep's cluster that loses or adds rows (a scheduler bug)",
    "no answer from node {n} on {iface}: {reason}": "needs a CAN bus (AF_CAN): the QEMU suite meets it",
    "node {n} refused the image: {abort}": "needs a CAN bus (AF_CAN): test-download-vcan produces it",
    "node {n} still runs fingerprint 0x{fp}, not the image's 0x{fp}": "a controller that accepts an image and never steps",
    "cannot read the flash file: {reason}": "a file that shrinks between fstat and read",
    "cannot read the knowledge slots: status {s}": "the host flash's geometry is fixed and fits",
    "step {n}: a downloaded knowledge base no longer binds or the engine refused it; the default drives on":
        "the image bound when committed, a control period before (its flash would have to change)",
    "the knowledge base name '{name}' takes {n} bytes; an image holds 1 to 32": "kb.xsd keeps names to 32 ASCII characters",
    "image section {name}: {n} records; an image holds at most 65535": "kb.xsd's limits keep every table far below",
    "image section {name}: a value does not fit its field ({detail})": "the lowered tables fit their C fields (a generator bug)",
    "not a usable knowledge image: no image": "robutt-sim always hands bind its buffer",
    "not a usable knowledge image: refused": "a status rb_kb_bind never returns",
    "not a usable knowledge image: more object classes than this runtime's maximum, RB_CFG_MAX_CLASSES ({n} in this robutt-sim)":
        ROBUTT_SIM_MAXIMA,
    "not a usable knowledge image: more input variables than this runtime's maximum, RB_CFG_MAX_INVARS ({n} in this robutt-sim)":
        ROBUTT_SIM_MAXIMA,
    "not a usable knowledge image: more input sets than this runtime's maximum, RB_CFG_MAX_SETS ({n} in this robutt-sim)":
        ROBUTT_SIM_MAXIMA,
    "not a usable knowledge image: more object-map cells than this runtime's maximum, RB_CFG_MAX_CELLS ({n} in this robutt-sim)":
        ROBUTT_SIM_MAXIMA,
    "not a usable knowledge image: more rules than this runtime's maximum, RB_CFG_MAX_RULES ({n} in this robutt-sim)":
        ROBUTT_SIM_MAXIMA,
    "not a usable knowledge image: more behaviours than this runtime's maximum, RB_CFG_MAX_BEHAVIOURS ({n} in this robutt-sim)":
        ROBUTT_SIM_MAXIMA,
    "not a usable knowledge image: more outputs than this runtime's maximum, RB_CFG_MAX_OUTPUTS ({n} in this robutt-sim)":
        ROBUTT_SIM_MAXIMA,
    "not a usable knowledge image: more output sets than this runtime's maximum, RB_CFG_MAX_OUTSETS ({n} in this robutt-sim)":
        ROBUTT_SIM_MAXIMA,
    "not a usable knowledge image: more input sets in one region than this runtime's maximum, RB_CFG_MAX_REGION_SETS ({n} in this robutt-sim)":
        ROBUTT_SIM_MAXIMA,
    "not a usable knowledge image: rules nested deeper than this runtime's maximum, RB_CFG_MAX_STACK ({n} in this robutt-sim)":
        ROBUTT_SIM_MAXIMA,
}


def test_every_catalogued_message_is_produced(produced):
    msgs = {p.message for p in produced}
    never = [f"{s}: {t}" for s, t, rx in templates()
             if not any(rx.match(m) for m in msgs) and t not in NO_CASE]
    assert not never, "catalogued but never produced by a case:\n  " + "\n  ".join(never)


def test_no_case_list_is_not_stale(produced):
    """A row that a case does produce comes off NO_CASE."""
    msgs = {p.message for p in produced}
    rows = {t: rx for _, t, rx in templates()}
    assert set(NO_CASE) <= set(rows)
    stale = [t for t in NO_CASE if any(rows[t].match(m) for m in msgs)]
    assert not stale, stale


def test_messages_name_file_and_line(produced):
    """Knowledge, environment and scenario errors point at a line."""
    for p in produced:
        if p.area in ("environment", "scenario") and "cannot open" not in p.message and "larger" not in p.message:
            assert p.line > 0 and p.file.endswith(".xml"), p
        # a file that cannot be read at all (missing, a folder, a FIFO, too large) has no line
        whole_file = ("no kb.xml", "cannot read file", "file is ")
        if p.area == "knowledge" and not p.message.startswith(whole_file):
            assert p.line > 0, p


def test_figure_number_of_cases(produced):
    n = len({(p.area, p.source) for p in produced})
    print(f"# bad-input cases run: {n}, distinct messages: {len({p.message for p in produced})}, "
          f"catalogue rows: {len(templates())}")
    assert n >= 130
