"""Fixtures of the envelope suite: robutt-sim comes from the host_sim
suite's fixture (ROBUTT_SIM, set by `make test-envelope`; default
build/host/robutt-sim), and fields.py is importable."""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parent))

_spec = importlib.util.spec_from_file_location("host_sim_conftest", ROOT / "tests" / "host_sim" / "conftest.py")
_host = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_host)
sim = _host.sim
