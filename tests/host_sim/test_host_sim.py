"""robutt-sim end to end: replay against the float reference, the closed
loop on every shipped scenario, bad input on the command line, the golden
CAN log. Run by `make test-host` on the ASan+UBSan build."""
from __future__ import annotations

import csv
import json
import math
import re
from pathlib import Path

import pytest
from lxml import etree

from conftest import DONE, HERE, ROOT, gen, run, task_of

SCENARIOS = sorted((ROOT / "host_sim" / "scenarios").glob("*.xml"))
REPLAY = sorted((HERE / "replay").glob("*.xml"))


def parse_outputs(text: str) -> list:
    """The steps of `--out -`: one document, an <outputs> root holding them."""
    root = etree.fromstring(text.encode())
    assert root.tag == "outputs", root.tag
    return list(root)


def report_bounds(kb: Path, name: str) -> dict:
    """The generator's own fixed-point error bound per output (--report)."""
    out = gen("build", kb, "-o", ROOT / "build" / "host-test" / name, "--report")
    assert out.returncode == 0, out.stderr
    b = {}
    section = False
    for line in out.stdout.splitlines():
        if line.startswith("output error bound"):
            section = True
            continue
        m = re.match(r"\s+(\w+)\s+([0-9.]+)\s", line)
        if section and m:
            b[m.group(1)] = float(m.group(2))
    assert b, out.stdout
    return b


@pytest.fixture(scope="module")
def bounds(kb):
    return report_bounds(kb, "gen-bounds")


def test_version_prints_the_fingerprint_it_was_built_with(sim):
    header = (ROOT / "build" / "gen" / "robutt_kb.h").read_text()
    fp = re.search(r'#define RB_KB_FINGERPRINT "([0-9a-f]+)"', header).group(1)
    out = run([sim, "--version"])
    assert out.returncode == 0
    assert f"fingerprint {fp}" in out.stdout


@pytest.mark.parametrize("env", REPLAY, ids=lambda p: p.stem)
def test_replay_matches_the_float_reference_within_the_reported_bound(sim, kb, bounds, env):
    ref = gen("eval", kb, env)
    assert ref.returncode == 0, ref.stderr
    out = run([sim, "replay", env, "--out", "-", "--quiet"])
    assert out.returncode == 0, out.stderr
    (got,) = parse_outputs(out.stdout)
    want = etree.fromstring(ref.stdout.encode())
    for name, bound in bounds.items():
        g, w = float(got.findtext(name)), float(want.findtext(name))
        diff = abs(g - w)
        if name == "phy":  # circular output
            diff = min(diff, 360.0 - diff)
        assert diff <= bound, f"{name}: sim {g} vs reference {w}, bound {bound}"
    assert got.findtext("status") == want.findtext("status")
    for b in want.findall("behaviour"):
        gb = got.find(f"behaviour[@name='{b.get('name')}']")
        assert gb.get("active") == b.get("active")
        assert abs(float(gb.get("activation")) - float(b.get("activation"))) <= 1e-3
    assert len(got.find("wheels")) == 3


def test_a_bad_snapshot_is_a_safe_stop_and_replay_goes_on(sim):
    rec = HERE / "corpus" / "env" / "recording_mixed.xml"
    out = run([sim, "replay", rec, "--out", "-", "--quiet"])
    assert out.returncode == 2
    assert out.stderr == f"{rec}:4: error: <distance>: 'oops' is not a number\n"
    docs = parse_outputs(out.stdout)
    assert [d.findtext("status") for d in docs] == ["ok", "stop", "ok"]
    stop = docs[1]
    assert float(stop.findtext("speed")) == 0.0
    assert stop.findtext("reason") == "input error"
    assert [w.text for w in stop.find("wheels")] == ["0", "0", "0"]
    assert all(b.get("active") == "false" for b in stop.findall("behaviour"))
    assert [d.get("t") for d in docs] == ["0.000000", "0.010000", "0.020000"]


def test_strict_stops_at_the_first_bad_snapshot(sim):
    rec = HERE / "corpus" / "env" / "recording_mixed.xml"
    out = run([sim, "replay", rec, "--out", "-", "--quiet", "--strict"])
    assert out.returncode == 2
    assert len(parse_outputs(out.stdout)) == 2
    assert "--strict: stopped at the bad step 1" in out.stderr  # step 1 is the bad one (issue 21)


def test_every_corpus_file_gives_one_message_and_no_crash(sim):
    """The whole environment corpus through the sanitized binary."""
    for f in sorted((HERE / "corpus" / "env").glob("*.xml")):
        out = run([sim, "replay", f, "--out", "-", "--quiet"])
        # too_many_objects.xml has 5: too many only for the C unit test's limit of 4
        good = f.name in ("good_table1.xml", "no_radius_ok.xml", "too_many_objects.xml")
        assert out.returncode == (0 if good else 2), (f.name, out.stderr)
        errors = [l for l in out.stderr.splitlines() if ": error: " in l]
        assert len(errors) == (0 if good else 1), (f.name, out.stderr)
        assert "Sanitizer" not in out.stderr and "runtime error" not in out.stderr


def test_more_objects_than_the_kb_takes_is_refused(sim, tmp_path):
    header = (ROOT / "build" / "gen" / "robutt_kb.h").read_text()
    limit = int(re.search(r"#define RB_KB_MAX_OBJECTS (\d+)", header).group(1))
    body = "".join(f"<obstacle><distance>{500 + i}</distance><heading>{i}</heading><radius>5</radius></obstacle>\n"
                   for i in range(limit + 1))
    f = tmp_path / "crowd.xml"
    f.write_text(f"<object>\n{body}</object>\n")
    out = run([sim, "replay", f, "--out", "-", "--quiet"])
    assert out.returncode == 2
    assert out.stderr == (f"{f}:{limit + 2}: error: too many objects: the knowledge base takes at most "
                          f"{limit} per snapshot\n")
    (doc,) = parse_outputs(out.stdout)
    assert doc.findtext("status") == "stop"


def test_every_bad_scenario_is_refused_with_exit_2(sim):
    for f in sorted((HERE / "corpus" / "scenario").glob("*.xml")):
        if f.name == "good.xml":
            continue
        out = run([sim, "run", f, "--quiet"])
        assert out.returncode == 2, (f.name, out.stderr)
        assert re.match(rf"{re.escape(str(f))}:\d+: error: ", out.stderr), out.stderr
        assert "Sanitizer" not in out.stderr and "runtime error" not in out.stderr


def test_folder_is_replayed_in_name_order(sim, tmp_path):
    out = run([sim, "replay", HERE / "replay", "--out", tmp_path, "--quiet", "--period-ms", "50"])
    assert out.returncode == 0, out.stderr
    files = sorted(tmp_path.glob("step-*.xml"))
    assert [f.name for f in files] == [f"step-{i:06d}.xml" for i in range(len(REPLAY))]
    assert etree.parse(str(files[1])).getroot().get("t") == "0.050000"


# issue 22: a scenario's task is its <goal> (reach without one); the follow
# scenario is for the follower knowledge (class person)
KB_OF = {"follow-person": "follower"}


@pytest.mark.parametrize("scenario", SCENARIOS, ids=lambda p: p.stem)
def test_shipped_scenario_does_its_task_without_collision(sim, follower_sim, scenario, tmp_path):
    res = tmp_path / "result.json"
    trace = tmp_path / "trace.csv"
    binary = follower_sim if KB_OF.get(scenario.stem) == "follower" else sim
    out = run([binary, "run", scenario, "--result", res, "--trace", trace, "--quiet"])
    r = json.loads(res.read_text())
    task = task_of(scenario)
    assert r["task"] == task
    assert r["outcome"] == DONE[task], (r["outcome"], r["hit"], r["loops"], r["follow"])
    assert out.returncode == 0
    assert r["min_clearance_mm"] is None or r["min_clearance_mm"] >= 0.0
    assert r["master"] == "RUN"
    rows = list(csv.DictReader(trace.open()))
    assert len(rows) == r["loops"] + 1  # the start row, then one per loop
    for col in ("t", "x", "y", "heading", "speed", "phy", "jog"):
        assert col in rows[0]
    assert float(rows[-1]["t"]) == pytest.approx(r["sim_time_s"])
    if task == "follow":
        f = r["follow"]
        # in band at the end of every judged loop; the trace's gaps say the same
        assert f["in_band_s"] == pytest.approx(f["judged_s"]) and f["judged_loops"] == r["loops"]
        gaps = [float(x["target_gap"]) for x in rows[1:]]
        assert f["band_min_mm"] <= min(gaps) and max(gaps) <= f["band_max_mm"]
        assert f["error_max_mm"] == pytest.approx(max(abs(g - f["set_point_mm"]) for g in gaps), abs=1e-3)
        assert f["error_mean_mm"] == pytest.approx(sum(abs(g - f["set_point_mm"]) for g in gaps) / len(gaps),
                                                   abs=1e-3)
    if task == "survive":
        assert r["goal"] is None and r["target_gap_mm"] is None and r["follow"] is None
        assert r["loops"] == int(etree.parse(str(scenario)).findtext("timeout_loops"))


SHIPPED = ROOT / "host_sim" / "scenarios"


def with_goal(tmp_path, name: str, old: str, new: str) -> Path:
    """A shipped scenario with its text changed (old must be in it)."""
    text = (SHIPPED / name).read_text()
    assert old in text
    p = tmp_path / name
    p.write_text(text.replace(old, new))
    return p


def test_follow_out_of_its_band_exits_6_with_the_figures(follower_sim, tmp_path):
    sc = with_goal(tmp_path, "follow-person.xml", 'min="800" max="2200"', 'min="1400" max="1700"')
    res = tmp_path / "r.json"
    out = run([follower_sim, "run", sc, "--result", res])
    assert out.returncode == 6, out.stderr
    r = json.loads(res.read_text())
    assert r["outcome"] == "out_of_band" and r["hit"] is None
    f = r["follow"]
    assert 0.0 < f["in_band_s"] < f["judged_s"] == pytest.approx(r["sim_time_s"])
    assert 0.0 < f["error_mean_mm"] < f["error_max_mm"]
    assert "  outcome            out_of_band\n" in out.stdout
    assert "  task               follow P1\n" in out.stdout
    assert f"  distance error     mean {f['error_mean_mm']:.1f} mm, max {f['error_max_mm']:.1f} mm\n" in out.stdout
    assert f"  time in band       {f['in_band_s']:.3f} s of {f['judged_s']:.3f} s judged\n" in out.stdout


def test_the_followed_person_is_an_obstacle_because_robot_xml_says_so(follower_sim, tmp_path):
    """knowledge/follower/robot.xml lists person as an obstacle class: a
    person walking back into the robot (which only goes forward) is a
    collision with the goal itself."""
    sc = tmp_path / "back.xml"
    sc.write_text('<scenario name="back">\n<robot x="0" y="0" radius="250"/>\n'
                  '<person name="P1" x="0" y="1500" radius="200" vx="0" vy="-400"/>\n'
                  '<goal object="P1" task="follow" min="800" max="2200"/>\n<timeout_loops>600</timeout_loops>\n'
                  '</scenario>\n')
    res = tmp_path / "r.json"
    out = run([follower_sim, "run", sc, "--result", res, "--quiet"])
    r = json.loads(res.read_text())
    assert (out.returncode, r["outcome"], r["hit"]) == (3, "collision", "P1")


def test_survive_collision_exits_3_and_an_ordinary_object_is_driven_over(sim, tmp_path):
    # an obstacle that comes at the robot from behind at 500 mm/s, faster than it can go
    sc = tmp_path / "chase.xml"
    sc.write_text('<scenario name="chase">\n<robot x="0" y="0" radius="250"/>\n'
                  '<obstacle name="O3" x="0" y="-2000" radius="50">\n<waypoint t="10" x="0" y="3000"/>\n'
                  '</obstacle>\n<goal task="survive"/>\n<timeout_loops>1500</timeout_loops>\n</scenario>\n')
    res, trace = tmp_path / "r.json", tmp_path / "t.csv"
    out = run([sim, "run", sc, "--result", res, "--trace", trace, "--quiet"])
    r = json.loads(res.read_text())
    assert (out.returncode, r["outcome"], r["hit"], r["task"], r["goal"]) == (3, "collision", "O3", "survive", None)
    assert {row["target_gap"] for row in csv.DictReader(trace.open())} == {"nan"}  # no goal object
    # MARMOT's robot.xml lists only `obstacle`: its reach behaviour drives
    # onto a <target> (not the goal here), the discs overlap, and that is no contact
    sc.write_text('<scenario name="onto">\n<robot x="0" y="0" radius="250"/>\n'
                  '<target name="T1" x="0" y="1000" radius="100"/>\n'
                  '<goal task="survive"/>\n<timeout_loops>1000</timeout_loops>\n</scenario>\n')
    out = run([sim, "run", sc, "--result", res, "--quiet"])
    r = json.loads(res.read_text())
    assert (out.returncode, r["outcome"]) == (0, "survived")
    p = r["final_pose"]
    assert math.hypot(p["x"], p["y"] - 1000.0) < 250.0 + 100.0  # overlapping T1


def test_a_reach_goal_named_by_goal_and_the_workbench_page_of_a_survive_run(sim, tmp_path):
    sc = with_goal(tmp_path, "paper-T5.xml", "  <time_slice>", '  <goal object="T1" task="reach"/>\n  <time_slice>')
    res = tmp_path / "r.json"
    plain = tmp_path / "plain.json"
    assert run([sim, "run", sc, "--result", res, "--quiet"]).returncode == 0
    assert run([sim, "run", SHIPPED / "paper-T5.xml", "--result", plain, "--quiet"]).returncode == 0
    a, b = json.loads(res.read_text()), json.loads(plain.read_text())
    for k in ("outcome", "loops", "path_length_mm", "min_clearance_mm", "target_gap_mm", "final_pose", "goal"):
        assert a[k] == b[k], k
    page = tmp_path / "s.html"
    assert run([sim, "run", SHIPPED / "survive-crossing.xml", "--html", page, "--quiet"]).returncode == 0
    assert '"task":"survive","target":null' in page.read_text()


def test_closed_loop_snapshots_agree_with_the_reference(sim, kb, bounds, tmp_path):
    """--env-out writes each loop's Table I file: the step output of that
    loop is the engine on exactly that file (no hysteresis before loop 0)."""
    sc = ROOT / "host_sim" / "scenarios" / "paper-T5.xml"
    out = run([sim, "run", sc, "--timeout-loops", "1", "--env-out", tmp_path / "env", "--out", tmp_path / "out",
               "--quiet"])
    assert out.returncode in (0, 4), out.stderr
    ref = gen("eval", kb, tmp_path / "env" / "env-000000.xml")
    assert ref.returncode == 0, ref.stderr
    want = etree.fromstring(ref.stdout.encode())
    got = etree.parse(str(tmp_path / "out" / "step-000000.xml")).getroot()
    for name, bound in bounds.items():
        assert abs(float(got.findtext(name)) - float(want.findtext(name))) <= bound


@pytest.mark.parametrize("gap", [400, 1000, 1400, 1800, 2600, 3600])
def test_follower_snapshots_agree_with_the_reference(follower_sim, gap, tmp_path):
    """knowledge/follower (issue 22) on the engine: loop 0 of the follow
    scenario with the person at each of its distance sets, against
    `robutt-gen eval` within the bound its build reports."""
    kb = ROOT / "knowledge" / "follower"
    sc = with_goal(tmp_path, "follow-person.xml", '<person name="P1" x="0" y="1700"',
                   f'<person name="P1" x="300" y="{gap + 200}"')
    out = run([follower_sim, "run", sc, "--timeout-loops", "1", "--env-out", tmp_path / "env",
               "--out", tmp_path / "out", "--quiet"])
    assert out.returncode in (0, 6), out.stderr
    ref = gen("eval", kb, tmp_path / "env" / "env-000000.xml")
    assert ref.returncode == 0, ref.stderr
    want = etree.fromstring(ref.stdout.encode())
    got = etree.parse(str(tmp_path / "out" / "step-000000.xml")).getroot()
    for name, bound in report_bounds(kb, "gen-bounds-follower").items():
        assert abs(float(got.findtext(name)) - float(want.findtext(name))) <= bound


def test_via_xml_gives_the_same_run(sim, tmp_path):
    sc = ROOT / "host_sim" / "scenarios" / "paper-T5.xml"
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    run([sim, "run", sc, "--trace", a, "--quiet"])
    run([sim, "run", sc, "--trace", b, "--quiet", "--via-xml"])
    assert a.read_text() == b.read_text()


def test_golden_can_log_is_byte_for_byte(sim, tmp_path):
    """tests/host_sim/golden/short.log was checked by hand once (see
    docs/host-sim.md, "The golden CAN log"); any change must be re-checked."""
    log = tmp_path / "short.log"
    out = run([sim, "run", HERE / "golden" / "short.xml", "--can-log", log, "--quiet"])
    assert out.returncode == 4  # 3 loops: a timeout by design
    assert log.read_bytes() == (HERE / "golden" / "short.log").read_bytes()


def test_can_in_feeds_recorded_frames(sim, tmp_path):
    """A full bus log (--can-log-rx) replayed with --can-in brings the master
    up again without the drive models: the same setpoints come out."""
    sc = HERE / "golden" / "short.xml"
    full, again = tmp_path / "full.log", tmp_path / "again.log"
    assert run([sim, "run", sc, "--can-log", full, "--can-log-rx", "--quiet"]).returncode == 4
    out = run([sim, "run", sc, "--can-in", full, "--can-log", again, "--quiet"])
    assert out.returncode == 4, out.stderr
    master = [l for l in full.read_text().splitlines()
              if re.search(r" (000|080|20[123]|60[123]|77F)#", l)]
    assert again.read_text().splitlines() == master


def test_emit_env_writes_perception_frames(sim, tmp_path):
    log = tmp_path / "env.log"
    out = run([sim, "replay", HERE / "replay" / "table1.xml", "--emit-env", log, "--quiet"])
    assert out.returncode == 0, out.stderr
    lines = log.read_text().splitlines()
    assert len(lines) == 4  # three objects and the end frame
    # object 0: target, distance 350.5 mm = 5608 = 0x0015E8, radius 80 = 0x000050, heading 0
    assert lines[0] == "(0000000000.000000) can0 1E000000#E81500500000" + "0000"
    assert lines[3].split()[2].startswith("1EFF0000#")


def test_usage_errors(sim):
    assert run([sim]).returncode == 1
    assert run([sim, "run"]).returncode == 1
    out = run([sim, "run", SCENARIOS[0], "--time-slice", "0.0125"])
    assert out.returncode == 1 and "whole number of ms" in out.stderr
    out = run([sim, "replay", "x.xml", "--bogus"])
    assert out.returncode == 1 and "unknown option '--bogus'" in out.stderr
