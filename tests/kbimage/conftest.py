"""Fixtures of the knowledge-image suite: robutt-sim comes from the
host_sim suite's fixture (ROBUTT_SIM, set by `make test-kbimage`; default
build/host/robutt-sim)."""
from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

_spec = importlib.util.spec_from_file_location("host_sim_conftest", ROOT / "tests" / "host_sim" / "conftest.py")
_host = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_host)
sim = _host.sim
run = _host.run
