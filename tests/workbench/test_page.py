"""The recorded page of the demo run (paper target + 50) in headless Chromium:
clean load, size and time, the timeline keys against trace.csv, the fired
rules and outputs against the output XML, the JSON against the schema of
docs/workbench.md, replay pages, determinism."""
from __future__ import annotations

import json
import re

import pytest
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys

from conftest import ROOT, console_errors, load, page_json, read_output_xml, record_figure, run


def open_page(browser, path):
    load(browser, path.as_uri())


def shown_step(browser) -> int:
    return int(browser.find_element(By.CSS_SELECTOR, '[data-robutt="step"]').text)


def shown_pose(browser):
    p = browser.find_element(By.CSS_SELECTOR, '[data-robutt="robot-pose"]')
    return tuple(float(p.get_attribute(k)) for k in ("data-x", "data-y", "data-heading"))


def press(browser, key, n=1):
    body = browser.find_element(By.TAG_NAME, "body")
    for _ in range(n):
        body.send_keys(key)


def scrub_to(browser, i):
    """The scrub bar, as a user drags it (its own input event)."""
    browser.execute_script(
        "var s = document.getElementById('tl-scrub'); s.value = arguments[0];"
        "s.dispatchEvent(new Event('input'));", str(i))
    assert shown_step(browser) == i


def test_loads_clean(browser, demo, shots):
    open_page(browser, demo["html"])
    assert console_errors(browser) == []
    assert shown_step(browser) == 0
    assert browser.find_elements(By.CSS_SELECTOR, '[data-robutt="fired"] li')
    browser.save_screenshot(str(shots / "demo-step-0.png"))
    # the figures (issue 17 asks for < 3 MB and interactive within 1 s)
    size = demo["html"].stat().st_size
    ready = [browser.execute_script("return window.robuttReadyMs")]
    for _ in range(2):
        open_page(browser, demo["html"])
        ready.append(browser.execute_script("return window.robuttReadyMs"))
    record_figure(shots, "demo page size", f"{size} bytes ({size / 2**20:.2f} MiB), {len(page_json(demo['html'])['steps'])} steps")
    record_figure(shots, "demo page interactive", "ms after navigation start, 3 loads: " + ", ".join(f"{r:.0f}" for r in ready))


def test_self_contained(demo):
    text = demo["html"].read_text(encoding="utf-8")
    # nothing to fetch: every src / href is inline data
    assert not re.search(r"<(script|link|img|iframe)[^>]*\b(src|href)=\"(?!data:)", text, re.I)
    assert "http://" not in text and "https://" not in text
    assert text.count('id="robutt-run"') == 1


def test_keys_follow_trace(browser, demo, shots):
    open_page(browser, demo["html"])
    trace = demo["trace"]
    n = len(page_json(demo["html"])["steps"])

    def check(i):
        assert shown_step(browser) == i
        x, y, h = shown_pose(browser)
        row = trace[i]  # the pose the step's snapshot was taken at
        assert (x, y, h) == (float(row["x"]), float(row["y"]), float(row["heading"])), i

    check(0)
    press(browser, Keys.ARROW_RIGHT, 5)
    check(5)
    press(browser, Keys.ARROW_LEFT, 2)
    check(3)
    press(browser, Keys.END)
    check(n - 1)
    browser.save_screenshot(str(shots / "demo-end.png"))
    press(browser, Keys.ARROW_LEFT)
    check(n - 2)
    press(browser, Keys.ARROW_RIGHT, 3)  # stops at the last step
    check(n - 1)
    press(browser, Keys.HOME)
    check(0)
    press(browser, Keys.ARROW_LEFT)      # and at the first
    check(0)
    scrub_to(browser, 150)
    check(150)
    press(browser, Keys.ARROW_RIGHT)
    check(151)
    assert console_errors(browser) == []


def test_space_plays_and_pauses(browser, demo):
    import time
    open_page(browser, demo["html"])
    press(browser, " ")  # 1x: 100 steps of 10 ms per second
    time.sleep(0.5)
    press(browser, " ")
    a = shown_step(browser)
    time.sleep(0.3)
    assert shown_step(browser) == a, "still moving after pause"
    assert 10 < a < 316, f"1x for about 0.5 s should pass some tens of 10 ms steps, at {a}"
    assert browser.find_element(By.ID, "tl-play").text == "play"


@pytest.mark.parametrize("i", [0, 1, 60, 100, 200, 316])
def test_fired_rules_and_outputs_match_xml(browser, demo, shots, i):
    open_page(browser, demo["html"])
    scrub_to(browser, i)
    xml = read_output_xml(demo["out"] / f"step-{i:06d}.xml")
    items = browser.find_elements(By.CSS_SELECTOR, '[data-robutt="fired"] li')
    shown = [(int(li.get_attribute("data-rule")), li.get_attribute("data-at"), float(li.get_attribute("data-strength")))
             for li in items]
    assert shown == xml["fired"]
    assert shown, "every demo step fires rules"
    # each entry shows its line and the rule's own XML text
    first = items[0]
    assert xml["fired"][0][1] in first.text
    kb = page_json(demo["html"])["kb"]
    assert first.find_element(By.TAG_NAME, "pre").get_attribute("textContent") == kb["rules"][xml["fired"][0][0] - 1]["xml"]
    for name, v in xml["outputs"].items():
        lab = browser.find_element(By.CSS_SELECTOR, f'[data-output="{name}"] .olabel')
        assert float(lab.get_attribute("data-value")) == v
    wheels = [int(td.text) for td in browser.find_elements(By.CSS_SELECTOR, '[data-robutt="drives"] tr[data-wheel] td:nth-child(3)')]
    assert wheels == xml["wheels"]
    if i == 100:
        browser.save_screenshot(str(shots / "demo-step-100.png"))


def test_json_matches_schema_and_run(demo):
    import jsonschema
    doc = (ROOT / "docs" / "workbench.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```json\n(.*?)```", doc, re.S)
    assert len(blocks) == 1
    schema = json.loads(blocks[0])
    jsonschema.Draft202012Validator.check_schema(schema)
    data = page_json(demo["html"])
    jsonschema.Draft202012Validator(schema).validate(data)
    steps = data["steps"]
    assert [s["step"] for s in steps] == list(range(len(steps)))
    assert len(steps) == len(list(demo["out"].glob("step-*.xml"))) == data["result"]["steps"]
    assert data["result"]["outcome"] == "reached"
    # the final pose is the trace's last row
    last = demo["trace"][len(steps)]
    assert data["result"]["final_pose"] == [float(last["x"]), float(last["y"]), float(last["heading"])]
    # each output's clipped heights: as many as it has sets
    assert all(len(s["alpha"]) == sum(len(v["sets"]) for v in data["kb"]["outputs"]) for s in steps)
    # a wrong page is caught: the schema is not a formality
    bad = json.loads(json.dumps(data))
    bad["steps"][3]["fired"][0][1] = 0
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.Draft202012Validator(schema).validate(bad)
    # issue 22: a survive run's page (no goal object: target null) fits it too
    assert data["scenario"]["task"] == "reach"
    page = demo["dir"] / "survive.html"
    r = run([demo["sim"], "run", ROOT / "host_sim" / "scenarios" / "survive-crossing.xml", "--html", page, "--quiet"])
    assert r.returncode == 0, r.stderr
    survive = page_json(page)
    jsonschema.Draft202012Validator(schema).validate(survive)
    assert (survive["scenario"]["task"], survive["scenario"]["target"]) == ("survive", None)
    assert survive["result"]["outcome"] == "survived"


def test_kb_description_matches_the_tables(demo, kb):
    data = page_json(demo["html"])["kb"]
    h = (ROOT / "build" / "gen" / "robutt_kb.h").read_text()
    lines = [int(x) for x in re.search(r"#define RB_KB_RULE_LINES \{ ([^}]*) \}", h).group(1).split(",")]
    assert [r["line"] for r in data["rules"]] == lines
    assert re.search(r'#define RB_KB_FINGERPRINT "([0-9a-f]+)"', h).group(1) == data["fingerprint"]
    src = (kb / data["rules_file"]).read_text().split("\n")
    for r in data["rules"]:
        assert r["xml"].startswith("<rule>") and r["xml"].endswith("</rule>")
        assert src[r["line"] - 1].strip().startswith("<rule")


def test_page_is_deterministic(sim, demo, tmp_path):
    from conftest import DEMO_SCENARIO
    r = run([sim, "run", DEMO_SCENARIO, "--html", tmp_path / "again.html", "--quiet"])
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "again.html").read_bytes() == demo["html"].read_bytes()
    assert not (tmp_path / "again.html.tmp").exists()


def test_replay_page(browser, sim, tmp_path, shots):
    """Recorded snapshots (the demo run's Table I files) replayed into a page:
    robot-centred, no world; fired rules as the replay's output XML."""
    from conftest import DEMO_SCENARIO
    env = tmp_path / "env"
    r = run([sim, "run", DEMO_SCENARIO, "--env-out", env, "--timeout-loops", "40", "--quiet"])
    assert r.returncode in (0, 4), r.stderr
    r = run([sim, "replay", env, "--html", tmp_path / "replay.html", "--out", tmp_path / "out", "--quiet"])
    assert r.returncode == 0, r.stderr
    data = page_json(tmp_path / "replay.html")
    assert data["mode"] == "replay" and data["scenario"] is None and len(data["steps"]) == 40
    open_page(browser, tmp_path / "replay.html")
    assert console_errors(browser) == []
    press(browser, Keys.ARROW_RIGHT, 7)
    assert shown_step(browser) == 7
    xml = read_output_xml(tmp_path / "out" / "step-000007.xml")
    shown = [(int(li.get_attribute("data-rule")), li.get_attribute("data-at"), float(li.get_attribute("data-strength")))
             for li in browser.find_elements(By.CSS_SELECTOR, '[data-robutt="fired"] li')]
    assert shown == xml["fired"]
    browser.save_screenshot(str(shots / "replay-step-7.png"))


def test_html_unwritable_is_an_error(sim, tmp_path):
    from conftest import DEMO_SCENARIO
    r = run([sim, "run", DEMO_SCENARIO, "--html", tmp_path / "no" / "such" / "run.html", "--quiet"])
    assert r.returncode == 1
    assert "error: cannot write" in r.stderr


def test_safe_stop_step_is_shown(browser, sim, tmp_path, shots):
    """A bad snapshot in a replay is the safe stop: no snapshot, no clipped
    sets; the page says so and draws the rest without a script error."""
    good = ROOT / "tests" / "host_sim" / "replay" / "table1.xml"
    bad = sorted((ROOT / "tests" / "host_sim" / "corpus" / "env").glob("*.xml"))[0]
    # 40 ms apart: the good snapshots stay within the 100 ms environment
    # timeout across the bad one, so the bus does not latch ENV_STALE
    r = run([sim, "replay", good, bad, good, "--period-ms", "40", "--html", tmp_path / "stop.html", "--quiet"])
    assert r.returncode == 2, r.stderr
    data = page_json(tmp_path / "stop.html")
    assert [s["status"] for s in data["steps"]] == ["ok", "stop", "ok"]
    assert data["steps"][1]["objects"] is None and data["steps"][1]["alpha"] is None
    open_page(browser, tmp_path / "stop.html")
    press(browser, Keys.ARROW_RIGHT)
    assert shown_step(browser) == 1
    st = browser.find_element(By.CSS_SELECTOR, '[data-robutt="status"]').text
    assert st.startswith("stop: input error")
    assert browser.find_elements(By.CSS_SELECTOR, '[data-robutt="fired"] li') == []
    press(browser, Keys.ARROW_RIGHT)
    assert browser.find_elements(By.CSS_SELECTOR, '[data-robutt="fired"] li')
    assert console_errors(browser) == []
    press(browser, Keys.ARROW_LEFT)
    browser.save_screenshot(str(shots / "replay-safe-stop.png"))


def test_generated_headers_are_deterministic(kb, tmp_path):
    import sys
    for i in (1, 2):
        r = run([sys.executable, "-m", "robutt_gen", "describe", kb, "-o", tmp_path / f"d{i}" / "robutt_kb_desc.h"])
        assert r.returncode == 0, r.stderr
        r = run([sys.executable, ROOT / "host_sim" / "tools" / "embed_workbench.py",
                 ROOT / "host_sim" / "workbench" / "page.html", "-o", tmp_path / f"d{i}" / "hs_wb_assets.h"])
        assert r.returncode == 0, r.stderr
    for name in ("robutt_kb_desc.h", "hs_wb_assets.h"):
        a, b = (tmp_path / d / name for d in ("d1", "d2"))
        assert a.read_bytes() == b.read_bytes()
        assert str(ROOT) not in a.read_text() and str(tmp_path) not in a.read_text()
    assert (tmp_path / "d1" / "robutt_kb_desc.h").read_bytes() == (ROOT / "build" / "gen" / "robutt_kb_desc.h").read_bytes()


def test_limit_field_rings_the_object(browser, demo, tmp_path):
    """The safety envelope's optional `limit` (docs/workbench.md): the page
    rings that object in red; without it, no red ring."""
    text = demo["html"].read_text(encoding="utf-8")
    data = page_json(demo["html"])
    k = next(i for i, o in enumerate(data["scenario"]["objects"]) if o["name"] == "O15")
    marked = text.replace('{"step":0,', '{"step":0,"limit":%d,' % k, 1)
    assert marked != text
    (tmp_path / "limit.html").write_text(marked, encoding="utf-8")

    def red_at_ring(path):
        open_page(browser, path)
        return browser.execute_script("""
            var o = JSON.parse(document.getElementById('robutt-run').textContent).scenario.objects[arguments[0]];
            var c = window.robutt.toCanvas(o.x, o.y), ctx = document.getElementById('world').getContext('2d');
            var s = ctx.getImageData(Math.round(c[0]) - 14, Math.round(c[1]) - 14, 29, 29).data, n = 0;
            for (var i = 0; i < s.length; i += 4) if (s[i] > 200 && s[i + 1] < 60 && s[i + 2] < 60) n++;
            return n;""", k)

    assert red_at_ring(tmp_path / "limit.html") > 10
    assert red_at_ring(demo["html"]) == 0
    assert console_errors(browser) == []


def test_threshold_column_shows_hysteresis_only_where_there_is_some(browser, demo):
    """The behaviours table's threshold cell: "0.10 -0.05" (on at the
    threshold, off below it less the hysteresis) for a behaviour with
    hysteresis, the threshold alone without (the default MARMOT's every
    behaviour: it read "0.10 -0.00")."""
    open_page(browser, demo["html"])
    kb = page_json(demo["html"])["kb"]
    rows = browser.find_elements(By.CSS_SELECTOR, "tr[data-behaviour]")
    assert [r.get_attribute("data-behaviour") for r in rows] == [b["name"] for b in kb["behaviours"]]
    for row, b in zip(rows, kb["behaviours"]):
        want = f"{b['threshold']:.2f}" + (f" \u2212{b['hysteresis']:.2f}" if b["hysteresis"] > 0 else "")
        assert row.find_elements(By.TAG_NAME, "td")[6].text == want, b["name"]


def _mu(s, x):
    """a set's degree at x, from its four points (a triangle's are a, b, b, c)"""
    a, b, c, d = s["points"]
    if s["type"] == "singleton":
        return 1.0 if x == a else 0.0
    t = 0.0 if x < a or x > d else 1.0 if b <= x <= c else (x - a) / (b - a) if x < b else (d - x) / (d - c)
    return 1 - t if s["type"] == "untrapeze" else t


def test_crowded_input_names_only_what_fits_and_the_tooltip_names_the_rest(browser, sim, tmp_path):
    """The default MARMOT's heading has 54 sets: drawn three rows deep, their
    names lay on top of each other. The sets an object's heading is in are
    drawn strong and named first, the rest faint, no two names overlap, and
    the tooltip at the pointer lists every set above 0 there. The page of
    blocked-ahead.xml (a target and three posts: not every set lit)."""
    page = tmp_path / "blocked.html"
    r = run([sim, "run", ROOT / "knowledge" / "marmot" / "blocked-ahead.xml", "--html", page, "--quiet"])
    assert r.returncode == 0, r.stderr
    open_page(browser, page)
    data = page_json(page)
    k, v = next((k, v) for k, v in enumerate(data["kb"]["inputs"]) if v["source"] == "heading")
    assert len(v["sets"]) > 12, "this check needs a crowded variable (the default MARMOT's heading)"
    canvas = browser.find_elements(By.CSS_SELECTOR, "#inputs canvas")[k]
    heads = [((o[2] / 16) % 360) for o in data["steps"][0]["objects"]]
    want_lit = [s["name"] for s in v["sets"] if any(_mu(s, h) > 0 for h in heads)]
    assert 0 < len(want_lit) < len(v["sets"])
    assert canvas.get_attribute("data-lit").split() == want_lit
    placed = []
    for item in canvas.get_attribute("data-labels").split():
        name, at = item.split("@")
        x, row = at.split(",")
        width = browser.execute_script(
            "var c = arguments[0].getContext('2d'); c.font = '10px sans-serif'; return c.measureText(arguments[1]).width;",
            canvas, name)
        placed.append((name, float(x), int(row), width))
    assert placed and all(p[0] in want_lit for p in placed), "a faint set was named"
    for i, a in enumerate(placed):
        assert 0 <= a[2] < 3 and 0 <= a[1] and a[1] + a[3] <= canvas.size["width"]
        for b in placed[:i]:
            assert a[2] != b[2] or a[1] + a[3] <= b[1] or b[1] + b[3] <= a[1], f"{a} overlaps {b}"
    # the tooltip at the pixel of the first object's heading (4 px margins)
    w = canvas.size["width"]
    px = round(4 + heads[0] / 360 * (w - 8))
    browser.execute_script(
        "var c = arguments[0]; c.dispatchEvent(new MouseEvent('mousemove', {clientX: c.getBoundingClientRect().left + arguments[1],"
        " clientY: c.getBoundingClientRect().top + 30}));", canvas, px)
    title = canvas.get_attribute("title")
    x = (px - 4) / (w - 8) * 360
    on = sorted(((s["name"], _mu(s, x)) for s in v["sets"] if _mu(s, x) > 0), key=lambda e: (-e[1], e[0]))
    assert title.startswith(f"heading {x:.1f} deg: ")
    assert title.split(": ", 1)[1].split(", ")[:len(on[:12])] == [f"{n} {m:.2f}" for n, m in on[:12]]
    assert console_errors(browser) == []
