"""Shared fixtures of the workbench suite: robutt-sim, the demo run and its
page, and one headless Chromium (Debian's chromium + chromium-driver,
driven by selenium) for the whole session.

`make test-workbench` sets ROBUTT_SIM, ROBUTT_SIM_ASAN (the live server), ROBUTT_KB and WB_OUT (screenshots,
build/workbench/); run by hand the defaults are build/host/robutt-sim,
knowledge/marmot and build/workbench.
"""
from __future__ import annotations

import csv
import json
import os
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DEMO_SCENARIO = ROOT / "host_sim" / "scenarios" / "paper-T50-0.01.xml"


def _abs(p) -> Path:
    p = Path(p)
    return p if p.is_absolute() else ROOT / p


@pytest.fixture(scope="session")
def sim() -> Path:
    p = _abs(os.environ.get("ROBUTT_SIM", "build/host/robutt-sim"))
    if not p.exists():
        pytest.fail(f"{p} is not built: run `make host`")
    return p


@pytest.fixture(scope="session")
def sim_asan(sim) -> Path:
    """The ASan + UBSan build for the live server (the plain one if not given)."""
    p = os.environ.get("ROBUTT_SIM_ASAN")
    return _abs(p) if p else sim


@pytest.fixture(scope="session")
def kb() -> Path:
    return _abs(os.environ.get("ROBUTT_KB", "knowledge/marmot"))


@pytest.fixture(scope="session")
def shots() -> Path:
    p = _abs(os.environ.get("WB_OUT", "build/workbench"))
    p.mkdir(parents=True, exist_ok=True)
    return p


def run(args, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, cwd=ROOT,
                          timeout=kw.pop("timeout", 300), **kw)


RUN_JSON = re.compile(r'<script type="application/json" id="robutt-run">(.*?)</script>', re.S)


def page_json(path: Path) -> dict:
    m = RUN_JSON.search(path.read_text(encoding="utf-8"))
    assert m, f"{path}: no robutt-run element"
    return json.loads(m.group(1))


def read_output_xml(path: Path) -> dict:
    """The values of one output XML (hs_output.c) the page must show."""
    from lxml import etree
    root = etree.parse(str(path)).getroot()
    return {
        "step": int(root.get("step")),
        "outputs": {c.tag: float(c.text) for c in root if c.tag in ("speed", "phy", "jog")},
        "fired": [(int(f.get("rule")), f.get("at"), float(f.get("strength"))) for f in root.findall("fired")],
        "wheels": [int(w.text) for w in root.find("wheels")],
        "status": root.findtext("status"),
    }


@pytest.fixture(scope="session")
def demo(sim, tmp_path_factory) -> dict:
    """The demo run: page, trace.csv and one output XML per step."""
    d = tmp_path_factory.mktemp("demo")
    r = run([sim, "run", DEMO_SCENARIO, "--html", d / "run.html", "--trace", d / "trace.csv",
             "--out", d / "out", "--quiet"])
    assert r.returncode == 0, r.stderr
    with open(d / "trace.csv", newline="") as fh:
        trace = {int(row["loop"]): row for row in csv.DictReader(fh)}
    return {"dir": d, "html": d / "run.html", "trace": trace, "out": d / "out", "sim": sim}


@pytest.fixture(scope="session")
def browser():
    from selenium import webdriver
    o = webdriver.ChromeOptions()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1400,1300",
              "--disable-extensions", "--no-first-run"):
        o.add_argument(a)
    o.binary_location = "/usr/bin/chromium"
    o.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    d = webdriver.Chrome(service=webdriver.ChromeService("/usr/bin/chromedriver"), options=o)
    d.set_page_load_timeout(30)
    yield d
    d.quit()


def console_errors(driver) -> list:
    return [entry for entry in driver.get_log("browser") if entry["level"] == "SEVERE"]


def wait_ready(driver, timeout=10.0):
    from selenium.webdriver.support.ui import WebDriverWait
    WebDriverWait(driver, timeout).until(lambda d: d.execute_script("return document.body && document.body.dataset.ready === '1'"))


def record_figure(shots: Path, name: str, value: str) -> None:
    """Speed and size are figures, not pass/fail: kept in build/workbench/figures.txt."""
    path = shots / "figures.txt"
    lines = [l for l in (path.read_text().splitlines() if path.exists() else []) if not l.startswith(name + ":")]
    lines.append(f"{name}: {value}")
    path.write_text("\n".join(sorted(lines)) + "\n")
    print(f"\n{name}: {value}")


def load(driver, url: str) -> None:
    """Open url with a clean console log (the last page's messages dropped)."""
    driver.get("about:blank")
    driver.get_log("browser")
    driver.get(url)
    wait_ready(driver)
