"""Live mode (robutt-sim serve) in headless Chromium: a scripted pointer drag
of an obstacle changes the shown outputs to what `robutt-sim replay` gives
for the same snapshot, within 100 ms of the engine's answer; run from
there; KB edits on disk shown with their file:line errors while the last
good KB keeps answering; bad requests answered with an error, never a
crash."""
from __future__ import annotations

import http.client
import json
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import WebDriverWait

from conftest import DEMO_SCENARIO, ROOT, console_errors, load, read_output_xml, record_figure, run


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def server(sim_asan, kb, tmp_path_factory):
    kbdir = tmp_path_factory.mktemp("kb") / "marmot"
    shutil.copytree(kb, kbdir)
    port = free_port()
    env = dict(os.environ, ROBUTT_GEN=str(Path(sys.executable).parent / "robutt-gen"))
    env.setdefault("ASAN_OPTIONS", "detect_leaks=1:abort_on_error=0")
    env.setdefault("UBSAN_OPTIONS", "halt_on_error=1:print_stacktrace=1")
    p = subprocess.Popen([str(sim_asan), "serve", str(DEMO_SCENARIO), "--port", str(port), "--kb", str(kbdir)],
                         cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = p.stdout.readline()
    assert line.startswith(f"robutt-sim serve: http://127.0.0.1:{port}/"), line + p.stderr.read()
    yield {"port": port, "proc": p, "kb": kbdir, "url": f"http://127.0.0.1:{port}/"}
    assert p.poll() is None, "the server died: " + p.stderr.read()
    p.terminate()
    _, err = p.communicate(timeout=20)
    assert p.returncode == 0, err
    assert "Sanitizer" not in err and "runtime error" not in err, err


def request(server, method, path, body=None, raw=None, headers=None):
    c = http.client.HTTPConnection("127.0.0.1", server["port"], timeout=20)
    data = raw if raw is not None else (json.dumps(body) if body is not None else None)
    c.request(method, path, body=data, headers=dict({"Content-Type": "application/json"}, **(headers or {})))
    r = c.getresponse()
    out = r.status, r.read()
    c.close()
    return out


def env_xml(kb_classes, objects) -> str:
    """The engine's Q4 snapshot as a Table I file (Q4 / 16 is exact in four decimals)."""
    parts = ['<?xml version="1.0"?>', "<object>"]
    for i, (cls, d, h, r) in enumerate(objects):
        c = kb_classes[cls]
        parts.append(f"  <{c}><name>o{i}</name><distance>{d / 16:.4f}</distance>"
                     f"<heading>{h / 16:.4f}</heading><radius>{r / 16:.4f}</radius></{c}>")
    parts.append("</object>")
    return "\n".join(parts) + "\n"


def shown_fired(browser):
    return [(int(li.get_attribute("data-rule")), li.get_attribute("data-at"), float(li.get_attribute("data-strength")))
            for li in browser.find_elements(By.CSS_SELECTOR, '[data-robutt="fired"] li')]


def test_drag_obstacle_matches_replay(browser, server, sim, tmp_path, shots):
    load(browser, server["url"])
    assert console_errors(browser) == []
    page = browser.execute_script("return JSON.parse(document.getElementById('robutt-run').textContent)")
    assert page["mode"] == "live"
    before = browser.execute_script("return window.robutt.shown()")
    # O15 stands 600 mm ahead, a little right of the robot's start: drag it across its path
    sc = page["scenario"]
    k = next(i for i, o in enumerate(sc["objects"]) if o["name"] == "O15")
    canvas = browser.find_element(By.ID, "world")
    cx, cy = browser.execute_script("return window.robutt.toCanvas(arguments[0], arguments[1])",
                                    sc["objects"][k]["x"], sc["objects"][k]["y"])
    size = canvas.size
    scale = size["width"] / int(canvas.get_attribute("width"))
    ActionChains(browser).move_to_element_with_offset(canvas, cx * scale - size["width"] / 2,
                                                      cy * scale - size["height"] / 2) \
        .click_and_hold().pause(0.05).move_by_offset(-6, 0).pause(0.05).move_by_offset(-6, 0).pause(0.05) \
        .move_by_offset(-8, 0).pause(0.2).release().perform()
    WebDriverWait(browser, 5).until(lambda d: d.execute_script(
        "return document.body.dataset.liveSeq && !window.robutt.busy"))
    time.sleep(0.3)  # the last answer drawn
    live = browser.execute_script("return window.robutt.shown()")
    assert live["objects"] != before["objects"], "the drag moved nothing"
    moved = browser.execute_script("return window.robutt.objectAt(arguments[0])", k)
    assert moved[0] < sc["objects"][k]["x"] - 20, moved
    status = browser.find_element(By.CSS_SELECTOR, '[data-robutt="live-status"]').text
    assert "engine answered in " in status, status
    record_figure(shots, "live drag, request to redraw", status.split("engine answered in ")[1])
    # the same snapshot through robutt-sim replay
    (tmp_path / "env.xml").write_text(env_xml(page["kb"]["classes"], live["objects"]))
    r = run([sim, "replay", tmp_path / "env.xml", "--out", tmp_path / "out", "--quiet"])
    assert r.returncode == 0, r.stderr
    xml = read_output_xml(tmp_path / "out" / "step-000000.xml")
    assert shown_fired(browser) == xml["fired"]
    for name, v in xml["outputs"].items():
        lab = browser.find_element(By.CSS_SELECTOR, f'[data-output="{name}"] .olabel')
        assert float(lab.get_attribute("data-value")) == v, name
    # live mode shows the wheel targets of that answer; replay shows what the
    # bus carried, which starts at rest and climbs the ramp: the same snapshot
    # held for 1.6 s (20 steps of 80 ms, under the 100 ms environment
    # timeout) brings the bus to those targets
    held = tmp_path / "held"
    held.mkdir()
    for i in range(20):
        (held / f"env-{i:02d}.xml").write_text(env_xml(page["kb"]["classes"], live["objects"]))
    r = run([sim, "replay", held, "--period-ms", "80", "--out", tmp_path / "held-out", "--quiet"])
    assert r.returncode == 0, r.stderr
    assert live["wheels"] == read_output_xml(tmp_path / "held-out" / "step-000019.xml")["wheels"]
    assert console_errors(browser) == []
    browser.save_screenshot(str(shots / "live-dragged.png"))

    # run from there: a whole run loads into the timeline
    browser.find_element(By.ID, "live-run").click()
    WebDriverWait(browser, 60).until(lambda d: "ran " in d.find_element(By.ID, "live-status").text)
    n = int(browser.find_element(By.ID, "n-steps").text)
    assert n > 10
    run_moved = browser.execute_script("return JSON.parse(JSON.stringify(window.robutt.objectAt(arguments[0])))", k)
    assert abs(run_moved[0] - moved[0]) < 1e-3 and abs(run_moved[1] - moved[1]) < 1e-3
    assert console_errors(browser) == []
    browser.save_screenshot(str(shots / "live-run-from-here.png"))


def test_eval_answers(server, shots):
    body = {"pose": [0, 0, 0], "t": 0, "objects": [[15, 300, 500]]}
    times = []
    for _ in range(20):
        t0 = time.perf_counter()
        st, data = request(server, "POST", "/api/eval", body)
        times.append((time.perf_counter() - t0) * 1000)
        assert st == 200
    step = json.loads(data)
    assert step["status"] == "ok" and step["fired"]
    # O15 where the body puts it: 300 mm east, 500 mm north of the robot at the origin
    cls, d, h, r = step["objects"][15]
    assert (cls, d, r) == (1, round(16 * (300 ** 2 + 500 ** 2) ** 0.5), 7 * 16)
    assert abs(h / 16 - 30.96) < 0.05
    times.sort()
    record_figure(shots, "live /api/eval round trip", f"median {times[10]:.1f} ms, max {times[-1]:.1f} ms (20 requests)")


@pytest.mark.parametrize("method,path,raw,status", [
    ("POST", "/api/eval", "{", 400),
    ("POST", "/api/eval", '{"pose":[0,0]}', 400),
    ("POST", "/api/eval", '{"objects":[[999,0,0]]}', 400),
    ("POST", "/api/eval", '{"objects":[[1,0,0],[1,5,5]]}', 400),
    ("POST", "/api/eval", '{"objects":[[1,1e300,0]]}', 400),
    ("POST", "/api/eval", '{"pose":[0,0,nan]}', 400),
    ("POST", "/api/eval", '{"bogus":1}', 400),
    ("POST", "/api/eval", '{"t":-1}', 400),
    ("POST", "/api/run", '{"pose":[300,400,0]}', 400),   # the robot on top of O-something: the scenario check says so
    ("POST", "/api/eval", "x" * 70000, 413),
    ("GET", "/api/eval", None, 405),
    ("GET", "/etc/passwd", None, 404),
    ("DELETE", "/", None, 405),
])
def test_bad_requests_get_errors(server, method, path, raw, status):
    st, data = request(server, method, path, raw=raw)
    assert st == status, data
    assert "error" in json.loads(data)
    st, _ = request(server, "GET", "/api/kb")
    assert st == 200, "the server went on"


def test_other_origins_and_hosts_are_refused(server):
    """A page of another site in the same browser, or a DNS name rebound to
    127.0.0.1, cannot drive the server (rebuild, run)."""
    body = {"objects": []}
    st, data = request(server, "POST", "/api/rebuild", body, headers={"Origin": "http://evil.example"})
    assert st == 403 and "error" in json.loads(data)
    st, _ = request(server, "POST", "/api/eval", body, headers={"Host": "evil.example"})
    assert st == 403
    st, _ = request(server, "POST", "/api/eval", body,
                    headers={"Origin": f"http://127.0.0.1:{server['port']}"})
    assert st == 200


def test_garbage_and_slow_clients(server):
    with socket.create_connection(("127.0.0.1", server["port"])) as s:
        s.sendall(b"\x00\x01garbage\r\n\r\n")
        assert s.recv(100).startswith(b"HTTP/1.0 400")
    with socket.create_connection(("127.0.0.1", server["port"])) as s:
        s.sendall(b"GET / HTTP/1.1\r\n" + b"X: " + b"y" * 9000)
        assert s.recv(100).startswith(b"HTTP/1.0 431")
    with socket.create_connection(("127.0.0.1", server["port"])) as s:
        s.sendall(b"POST /api/eval HTTP/1.1\r\nContent-Length: 100\r\n\r\n{")  # then silence
        s.settimeout(10)
        assert s.recv(100).startswith(b"HTTP/1.0 408")
    assert request(server, "GET", "/api/kb")[0] == 200
    assert server["proc"].poll() is None


def test_listens_on_loopback_only(server):
    out = subprocess.run(["ss", "-ltnH", f"sport = :{server['port']}"], capture_output=True, text=True)
    if out.returncode != 0:
        pytest.skip("ss is not available")
    addrs = {line.split()[3] for line in out.stdout.splitlines() if line.strip()}
    assert addrs == {f"127.0.0.1:{server['port']}"}


def wait_kb(server, pred, timeout=20.0):
    end = time.time() + timeout
    while time.time() < end:
        st, data = request(server, "GET", "/api/kb")
        k = json.loads(data)
        if pred(k):
            return k
        time.sleep(0.3)
    raise AssertionError(f"the KB state never came: {k}")


def test_kb_edit_shows_errors_and_keeps_the_last_good(browser, server, shots):
    rules = server["kb"] / "rules.xml"
    good = rules.read_text()
    lines = good.split("\n")
    i = next(n for n, l in enumerate(lines) if "<speed>fast</speed>" in l)
    lines[i] = lines[i].replace("<speed>fast</speed>", "<speed>warp</speed>")
    try:
        rules.write_text("\n".join(lines))
        k = wait_kb(server, lambda k: k["errors"])
        assert k["changed"] is True
        assert f"rules.xml:{i + 1}: error:" in k["errors"] and "warp" in k["errors"]
        st, _ = request(server, "POST", "/api/rebuild", {})
        assert st == 409  # never rebuilt onto a broken KB
        # the last good KB keeps answering
        st, data = request(server, "POST", "/api/eval", {"objects": []})
        assert st == 200 and json.loads(data)["fired"]
        load(browser, server["url"])
        WebDriverWait(browser, 10).until(
            lambda d: "warp" in d.find_element(By.CSS_SELECTOR, '[data-robutt="kb-errors"]').text)
        assert f"rules.xml:{i + 1}: error:" in browser.find_element(By.CSS_SELECTOR, '[data-robutt="kb-errors"]').text
        browser.save_screenshot(str(shots / "live-kb-error.png"))
    finally:
        rules.write_text(good)
        browser.get("about:blank")  # stop the page's polling before the server goes
    k = wait_kb(server, lambda k: not k["errors"])
    assert k["changed"] is True  # the files were touched: the page offers a rebuild


def test_rebuild_restarts_in_place(sim, tmp_path):
    """POST /api/rebuild runs the build (here ROBUTT_MAKE=true, a build that
    changes nothing) and the server restarts on the same port."""
    port = free_port()
    env = dict(os.environ, ROBUTT_MAKE="true", ROBUTT_GEN=str(Path(sys.executable).parent / "robutt-gen"))
    p = subprocess.Popen([str(sim), "serve", str(DEMO_SCENARIO), "--port", str(port)], cwd=ROOT, env=env,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().startswith("robutt-sim serve:")
        srv = {"port": port}
        st, data = request(srv, "POST", "/api/rebuild", {})
        assert st == 200 and json.loads(data)["ok"] is True
        assert p.stdout.readline().startswith("robutt-sim serve:")  # the restarted server's banner
        st, data = request(srv, "POST", "/api/eval", {"objects": []})
        assert st == 200 and json.loads(data)["fired"]
        assert p.poll() is None
    finally:
        p.terminate()
        p.wait(timeout=20)


def test_run_from_here_keeps_the_goal_and_task(sim_asan, tmp_path):
    """Issue 22: "run from here" writes the scenario again (hs_wb_live.c):
    its <goal> comes with it, so a follow scenario stays a follow run (and
    the goal the same object), and a survive one has no goal object."""
    text = (ROOT / "host_sim" / "scenarios" / "paper-T5.xml").read_text()
    follow = text.replace("  <reach_distance>50</reach_distance>\n",
                          '  <goal object="T1" task="follow" min="0" max="900" settle="1"/>\n')
    assert follow != text
    for name, body, want in (("follow.xml", follow, '"task":"follow","target":0,'),
                             ("survive.xml", (ROOT / "host_sim" / "scenarios" / "survive-crossing.xml").read_text(),
                              '"task":"survive","target":null,')):
        sc = tmp_path / name
        sc.write_text(body)
        port = free_port()
        env = dict(os.environ, ROBUTT_GEN=str(Path(sys.executable).parent / "robutt-gen"))
        p = subprocess.Popen([str(sim_asan), "serve", str(sc), "--port", str(port)], cwd=ROOT, env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            assert p.stdout.readline().startswith("robutt-sim serve:")
            st, data = request({"port": port}, "POST", "/api/run", {"pose": [0, -300, 0], "t": 0.5})
            assert st == 200, data
            assert want in data.decode()
            assert p.poll() is None
        finally:
            p.terminate()
            p.wait(timeout=20)


def test_serve_watches_the_folder_it_was_built_from(tmp_path):
    """A robutt-sim built from a folder whose name is not its base's (here
    `trailer/`, holding knowledge/follower, named `follower`) watches and
    rebuilds that folder: /api/kb names it and finds no error. (It used to
    look for knowledge/<name>: a folder that need not exist, so a base
    kept anywhere else could never be rebuilt from the page.)"""
    kb = tmp_path / "trailer"
    shutil.copytree(ROOT / "knowledge" / "follower", kb)
    mk = subprocess.run(["make", "--no-print-directory", "host", f"KB={kb}"], cwd=ROOT, capture_output=True,
                        text=True, timeout=600)
    assert mk.returncode == 0, mk.stderr
    sim = ROOT / "build" / "host-trailer" / "robutt-sim"
    port = free_port()
    env = dict(os.environ, ROBUTT_GEN=str(Path(sys.executable).parent / "robutt-gen"))
    p = subprocess.Popen([str(sim), "serve", str(ROOT / "host_sim" / "scenarios" / "follow-person.xml"),
                          "--port", str(port)], cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    try:
        assert p.stdout.readline().startswith("robutt-sim serve:")
        st, data = request({"port": port}, "GET", "/api/kb")
        assert st == 200
        answer = json.loads(data)
        assert answer["kb"] == str(kb) and answer["errors"] is None and answer["changed"] is False
    finally:
        p.terminate()
        p.wait(timeout=20)
    shutil.rmtree(ROOT / "build" / "host-trailer", ignore_errors=True)
    shutil.rmtree(ROOT / "build" / "gen-trailer", ignore_errors=True)
