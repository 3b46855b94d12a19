"""CAN bus load of a robot description at its own bit rate (robot.xml
canopen/bitrate), for `robutt-gen build --report`.

Counted: per control period one SYNC (no data), RPDO1 and TPDO1 of every
drive; the master's heartbeat every master_period and each drive's every
drive_period (1 byte). Boot-time SDOs and EMCY are not steady traffic and
are left out. A classic base frame (11-bit id) of n data bytes is 47 + 8 n
bits; bit stuffing adds at most (34 + 8 n - 1) / 4 bits (the stuffed part is
34 + 8 n bits long, one stuff bit per 4 after the first 5). docs/can-protocol.md
gives the same figures.
"""
from __future__ import annotations


def frame_bits(dlc: int, worst: bool) -> int:
    base = 47 + 8 * dlc
    return base + (34 + 8 * dlc - 1) // 4 if worst else base


def _frames_per_second(rb) -> list[tuple[int, float]]:
    """(dlc, frames per second) of the steady traffic."""
    n, period = len(rb.wheels), rb.control_period
    return [(0, 1000 / period), (rb.rpdo.dlc, n * 1000 / period), (rb.tpdo.dlc, n * 1000 / period),
            (1, 1000 / rb.master_hb), (1, n * 1000 / rb.drive_hb)]


def bits_per_second(rb) -> tuple[int, int]:
    """(nominal, worst-case stuffed) bits per second, rounded."""
    fps = _frames_per_second(rb)
    return tuple(round(sum(f * frame_bits(dlc, worst) for dlc, f in fps)) for worst in (False, True))


def report_lines(rb) -> list[str]:
    nominal, worst = bits_per_second(rb)
    n = len(rb.wheels)
    return [f"CAN bus load at {rb.bitrate / 1000:g} kbit/s (robot.xml canopen/bitrate): SYNC, {n} RPDO1 and "
            f"{n} TPDO1 every {rb.control_period} ms, heartbeats every {rb.master_hb} ms (master) and "
            f"{rb.drive_hb} ms (drives)",
            f"  {100 * nominal / rb.bitrate:.1f} % nominal ({nominal} bit/s), "
            f"{100 * worst / rb.bitrate:.1f} % with worst-case bit stuffing ({worst} bit/s)"]
