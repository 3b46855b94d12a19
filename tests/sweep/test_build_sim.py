"""build_sim: where `make host KB=...` leaves robutt-sim (mk/50-host.mk)."""
import subprocess


def test_build_sim_names_the_folder_make_uses(tmp_path, monkeypatch):
    """mk/50-host.mk builds knowledge/marmot (so spelt) into build/host and
    any other KB into build/host-<name>: build_sim must look where make built."""
    from robutt_sweep import sim
    calls = []
    monkeypatch.setattr(sim.subprocess, "run",
                        lambda cmd, **kw: calls.append(cmd) or subprocess.CompletedProcess(cmd, 0, "", ""))
    root = sim.REPO
    assert sim.build_sim(root / "knowledge" / "marmot") == root / "build" / "host" / "robutt-sim"
    assert calls[-1][-1] == "KB=knowledge/marmot"
    assert sim.build_sim(tmp_path / "kb2") == root / "build" / "host-kb2" / "robutt-sim"
    assert calls[-1][-1] == f"KB={tmp_path / 'kb2'}"
