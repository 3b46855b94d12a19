"""Shared fixtures of the host_sim suite: where robutt-sim and the KB are.

`make test-host` sets ROBUTT_SIM (the ASan+UBSan build), ROBUTT_KB,
ROBUTT_BUILD and ROBUTT_SIM_FOLLOWER (knowledge/follower's build); run by
hand, the defaults are build/host/robutt-sim, knowledge/marmot and
build/host-follower/robutt-sim.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from lxml import etree

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent


def built(variable: str, default: Path, make: str) -> Path:
    """The binary $variable names (relative to the repository), else default."""
    p = Path(os.environ.get(variable, default))
    if not p.is_absolute():
        p = ROOT / p
    if not p.exists():
        pytest.fail(f"{p} is not built: run `{make}`")
    return p


@pytest.fixture(scope="session")
def sim() -> Path:
    return built("ROBUTT_SIM", ROOT / "build" / "host" / "robutt-sim", "make host")


@pytest.fixture(scope="session")
def follower_sim() -> Path:
    """robutt-sim built with knowledge/follower (class person), for the
    follow scenario: `make test-host` builds it (ROBUTT_SIM_FOLLOWER)."""
    return built("ROBUTT_SIM_FOLLOWER", ROOT / "build" / "host-follower" / "robutt-sim",
                 "make host KB=knowledge/follower")


@pytest.fixture(scope="session")
def kb() -> Path:
    p = Path(os.environ.get("ROBUTT_KB", ROOT / "knowledge" / "marmot"))
    return p if p.is_absolute() else ROOT / p


# a scenario's task (its <goal task=...>, reach without one) and the
# outcome that means it was done
DONE = {"reach": "reached", "follow": "in_band", "survive": "survived"}


def task_of(scenario: Path) -> str:
    goal = etree.parse(str(scenario)).find("goal")
    return "reach" if goal is None else goal.get("task", "reach")


def run(args, **kw) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env.setdefault("ASAN_OPTIONS", "detect_leaks=1:abort_on_error=0")
    env.setdefault("UBSAN_OPTIONS", "halt_on_error=1:print_stacktrace=1")
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, cwd=ROOT, env=env,
                          timeout=kw.pop("timeout", 300), **kw)


def gen(*args) -> subprocess.CompletedProcess:
    return run([sys.executable, "-m", "robutt_gen", *args])
