#!/usr/bin/env python3
"""sim_drives.py - simulated CiA 402 drives in profile velocity mode, for
testing Robutt's CANopen master on a real bus (SocketCAN: socket.AF_CAN, or
python-can with --python-can) or on candump -L logs (no kernel needed).

This is a separate, independent drive model: it shares no code with
Robutt's built-in drive model (host_sim/), so that the two can catch each
other's misreadings of CiA 301 / CiA 402.

Each drive (one per node id):
  - is switched on after --boot-ms (+ per-node --late; deaf and silent
    until then) and sends its boot-up (0x700+n = 00), or with --powered
    was on before the start (pre-operational, no boot-up frame); boots
    again after NMT reset node / reset communication;
  - NMT: start, stop, pre-operational, resets (0x000);
  - SDO expedited download and upload (0x600+n -> 0x580+n) on a small
    object dictionary; configured objects answer with an abort instead;
  - CiA 402 state machine from the controlword (RPDO1 or SDO 0x6040);
    a quick stop follows 0x605A (0: off at once; 1-4: ramp down, then
    switch on disabled; 5-8: ramp down and stay in quick stop active);
  - RPDO1 0x200+n: controlword u16 + target velocity i32, little-endian,
    6 bytes, actuated on the next SYNC (synchronous, transmission type 1);
  - TPDO1 0x180+n on every SYNC while operational: statusword u16 +
    velocity actual i32; velocity follows the target only in operation
    enabled with mode of operation 3 (profile velocity), else it is 0;
  - heartbeat 0x700+n every producer time (0x1017, default --heartbeat-ms);
  - EMCY 0x080+n on a fault (error code, error register 0x01) and an
    EMCY 0x0000 when the fault is reset;
  - scheduled faults: --fault N@MS[:CODE], --emcy N@MS[:CODE] (a warning
    EMCY, the drive keeps running), --die N@MS (falls silent: no heartbeat,
    no TPDO, nothing), --abort N:IDX:SUB[:CODE].

Modes:
  socketcan  sim_drives.py --can vcan0 --nodes 1,2,3 --duration 20
  log        sim_drives.py --log-in master.log --log-out drives.log
             (answers a recorded master log frame by frame, in virtual time)

--setpoints FILE writes one JSON line per SYNC and node with the actuated
controlword and target velocity, and the state: what the drive "decoded".
SIGTERM / SIGINT end the socketcan mode cleanly (summary on stderr, with
the frames the kernel dropped for want of room in the socket); so does
--idle-exit S once the bus has been quiet for S s. The socketcan mode hands
each frame to the drives at the time the kernel received it (SO_TIMESTAMPNS),
with the timers due before it first, so a process that reads its socket late
(starved under TCG) acts as the bus had it, as the log mode does.
"""
import argparse
import heapq
import json
import os
import signal
import struct
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "replay"))
import canlog  # noqa: E402  (tests/replay/canlog.py)
from canlog import Frame  # noqa: E402

ME = "tests/integration/sim_drives.py"

# CiA 402 states (names as in canlog.cia402_state) and their statusword bits.
NOT_READY, SO_DISABLED, READY, SWITCHED_ON, OP_ENABLED, QUICK_STOP, FAULT_REACTION, FAULT = range(8)
SW_BITS = {NOT_READY: 0x0000, SO_DISABLED: 0x0040, READY: 0x0021, SWITCHED_ON: 0x0023,
           OP_ENABLED: 0x0027, QUICK_STOP: 0x0007, FAULT_REACTION: 0x000F, FAULT: 0x0008}
SW_REMOTE = 0x0200
SW_VOLTAGE = 0x0010
SW_WARNING = 0x0080
SW_TARGET_REACHED = 0x0400

NMT_INIT, NMT_PREOP, NMT_OP, NMT_STOPPED = "init", "pre-operational", "operational", "stopped"
HB_BYTE = {NMT_PREOP: 0x7F, NMT_OP: 0x05, NMT_STOPPED: 0x04}


def od_defaults(node):
    """(index, sub) -> [size, value, writable]: the objects a drive knows.
    Objects not listed answer an SDO with abort 0x06020000 / 0x06090011."""
    od = {
        (0x1000, 0): [4, 0x00020192, False],      # device type: CiA 402 servo
        (0x1001, 0): [1, 0, False],               # error register
        (0x1005, 0): [4, 0x80, True],             # COB-ID SYNC
        (0x1006, 0): [4, 0, True],                # communication cycle period, us
        (0x1016, 0): [1, 4, False],               # consumer heartbeat: 4 entries
        (0x1017, 0): [2, 0, True],                # producer heartbeat time, ms
        (0x1018, 0): [1, 4, False],
        (0x1018, 1): [4, 0x00000ABC, False],      # vendor id (made up)
        (0x1018, 2): [4, 0x00000402, False],
        (0x1018, 3): [4, 0x00010000, False],
        (0x1018, 4): [4, node, False],
        (0x1029, 0): [1, 1, False],               # error behaviour: 1 entry
        (0x1029, 1): [1, 0, True],                # communication error: 0 = pre-operational
        (0x6040, 0): [2, 0, True],                # controlword
        (0x6041, 0): [2, 0, False],               # statusword
        (0x6007, 0): [2, 1, True],                # abort connection option code (1: fault)
        (0x605A, 0): [2, 2, True],                # quick stop option code
        (0x6060, 0): [1, 0, True],                # modes of operation
        (0x6061, 0): [1, 0, False],               # modes of operation display
        (0x606C, 0): [4, 0, False],               # velocity actual value
        (0x607F, 0): [4, 0x7FFFFFFF, True],       # max profile velocity
        (0x6083, 0): [4, 0, True],                # profile acceleration
        (0x6084, 0): [4, 0, True],                # profile deceleration
        (0x6085, 0): [4, 0, True],                # quick stop deceleration
        (0x60FF, 0): [4, 0, True],                # target velocity
    }
    for k in range(1, 5):
        od[(0x1016, k)] = [4, 0, True]            # node id << 16 | time ms
    for k in range(4):
        # PDO k+1: RPDO 0x200 + 0x100 k, TPDO 0x180 + 0x100 k; only PDO1
        # is valid (bit 31 clear) and mapped by default.
        valid = 0 if k == 0 else 0x80000000
        od[(0x1400 + k, 0)] = [1, 2, False]
        od[(0x1400 + k, 1)] = [4, valid | (0x200 + 0x100 * k + node), True]
        od[(0x1400 + k, 2)] = [1, 1, True]
        od[(0x1800 + k, 0)] = [1, 5, False]
        od[(0x1800 + k, 1)] = [4, valid | (0x180 + 0x100 * k + node), True]
        od[(0x1800 + k, 2)] = [1, 1, True]
        od[(0x1800 + k, 3)] = [2, 0, True]
        od[(0x1800 + k, 5)] = [2, 0, True]
        od[(0x1600 + k, 0)] = [1, 0, True]
        od[(0x1A00 + k, 0)] = [1, 0, True]
        for e in range(1, 9):
            od[(0x1600 + k, e)] = [4, 0, True]
            od[(0x1A00 + k, e)] = [4, 0, True]
    od[(0x1600, 0)][1], od[(0x1600, 1)][1], od[(0x1600, 2)][1] = 2, 0x60400010, 0x60FF0020
    od[(0x1A00, 0)][1], od[(0x1A00, 1)][1], od[(0x1A00, 2)][1] = 2, 0x60410010, 0x606C0020
    return od


class Drive:
    """One CiA 402 drive. Pure logic: frames in, frames out, time passed in
    (seconds, any origin). Outgoing frames are (due_time, Frame)."""

    def __init__(self, node, cfg):
        self.node = node
        self.cfg = cfg
        # log mode: a fixed delay (+20 us per node id: a deterministic order);
        # on a bus (latency_us < 0) answers go out at once
        self.latency = cfg.latency_us * 1e-6 + node * 20e-6 if cfg.latency_us >= 0 else 0.0
        self.dead = False
        self.off = False          # not switched on yet (power_on)
        self._cons = None         # consumers() cache
        self._lines = 0           # setpoint lines since the last flush
        self.nmt = NMT_INIT
        self.od = od_defaults(node)
        self.state = NOT_READY
        self.cw_last = 0
        self.target = 0
        self.velocity = 0
        self.rpdo = None          # (controlword, target) waiting for SYNC
        self.fault_code = 0
        self.warning = False
        self.boot_due = None
        self.hb_due = None
        self.rx_rpdo = 0
        self.extra = []           # frames a controlword written by SDO caused
        self.bad_rpdo = 0
        self.syncs = 0
        self.hb_seen = {}         # producer node -> time of its last heartbeat
        self.tx_tpdo = 0
        self.setpoints = []       # dicts, one per SYNC while operational

    # -- helpers
    def _f(self, cid, data):
        return Frame(0.0, cid, bytes(data), iface=self.cfg.iface)

    def statusword(self):
        sw = SW_BITS[self.state] | SW_REMOTE
        if self.state not in (NOT_READY, SO_DISABLED, FAULT):
            sw |= SW_VOLTAGE
        if self.warning:
            sw |= SW_WARNING
        if self.state == OP_ENABLED and self.velocity == self.target:
            sw |= SW_TARGET_REACHED
        return sw

    def _sync_od(self):
        self.od[(0x6041, 0)][1] = self.statusword()
        self.od[(0x6061, 0)][1] = self.od[(0x6060, 0)][1]
        self.od[(0x606C, 0)][1] = self.velocity & 0xFFFFFFFF
        self.od[(0x1001, 0)][1] = 0x01 if self.state in (FAULT, FAULT_REACTION) else 0

    # -- lifecycle
    def power_on(self, t, delay):
        """Switched on at t + delay: off (deaf and silent) until then, then
        the boot-up message."""
        self.off = True
        self.boot_due = t + delay

    def powered_before(self, t):
        """Switched on before t: booted already (its boot-up message is not
        in the log), pre-operational, heartbeat at --heartbeat-ms."""
        self.off = False
        self.nmt = NMT_PREOP
        self.state = SO_DISABLED
        self._arm_heartbeat(t)

    def _reset(self, t, node_reset):
        if node_reset:
            self.od = od_defaults(self.node)
            self._cons = None
            self.state = NOT_READY
            self.target = self.velocity = 0
            self.fault_code, self.warning = 0, False
        else:   # reset communication: only the 0x1000-0x1FFF objects
            for k, v in od_defaults(self.node).items():
                if k[0] < 0x2000:
                    self.od[k] = v
            self._cons = None
        self.hb_seen = {}
        self.syncs = 0
        self.nmt = NMT_INIT
        self.hb_due = None
        self.rpdo = None
        self.boot_due = t + self.cfg.reset_ms * 1e-3

    def consumers(self):
        """[(producer, seconds)] of the active 0x1016 entries, cached: the
        event loop asks on every frame (a cost that counts under TCG)."""
        if self._cons is None:
            self._cons = [((e >> 16) & 0x7F, (e & 0xFFFF) * 1e-3)
                          for e in (self.od[(0x1016, k)][1] for k in range(1, 5)) if e & 0xFFFF]
        return self._cons

    def next_deadline(self):
        if self.dead:
            return None
        ds = [d for d in (self.boot_due, self.hb_due) if d is not None]
        for prod, sec in self.consumers():
            last = self.hb_seen.get(prod)
            if last is not None:
                ds.append(last + sec + 1e-6)
        return min(ds) if ds else None

    def on_time(self, t):
        out = []
        if self.dead:
            return out
        if self.boot_due is not None and t >= self.boot_due:
            self.boot_due = None
            self.off = False
            self.nmt = NMT_PREOP
            if self.state == NOT_READY:
                self.state = SO_DISABLED   # transition 1, automatic
            out.append((t, self._f(0x700 + self.node, [0x00])))
            self._arm_heartbeat(t)
        if self.hb_due is not None and t >= self.hb_due:
            out.append((t, self._f(0x700 + self.node, [HB_BYTE[self.nmt]])))
            self._arm_heartbeat(self.hb_due)
        return out + self._check_consumers(t)

    def _hb_period(self):
        ms = self.od[(0x1017, 0)][1] or self.cfg.heartbeat_ms
        return ms * 1e-3 if ms else None

    def _arm_heartbeat(self, base):
        p = self._hb_period()
        self.hb_due = base + p if p and self.nmt != NMT_INIT else None

    # -- scheduled events
    def die(self):
        self.dead = True

    def fault(self, t, code):
        if self.dead or self.nmt == NMT_INIT:
            return []
        self.state = FAULT      # fault reaction is instantaneous here
        self.fault_code = code
        self.target = self.velocity = 0
        self._sync_od()
        return [(t, self._f(0x080 + self.node, struct.pack("<HB5s", code, 0x01, b"\0" * 5)))]

    def warn(self, t, code):
        if self.dead or self.nmt == NMT_INIT:
            return []
        self.warning = True
        return [(t, self._f(0x080 + self.node, struct.pack("<HB5s", code, 0x08, b"\0" * 5)))]

    # -- CiA 402 device control
    def controlword(self, t, cw):
        out = []
        rising_reset = (cw & 0x80) and not (self.cw_last & 0x80)
        self.cw_last = cw
        self.od[(0x6040, 0)][1] = cw
        s = self.state
        if s == FAULT:
            if rising_reset:               # transition 15
                self.state = SO_DISABLED
                self.fault_code = 0
                self.warning = False
                out.append((t + self.latency,
                            self._f(0x080 + self.node, struct.pack("<HB5s", 0, 0, b"\0" * 5))))
            return out
        if s in (NOT_READY, FAULT_REACTION):
            return out
        cmd = canlog.cia402_command(cw)
        if cmd == "disable voltage":
            self.state = SO_DISABLED
        elif cmd == "quick stop":
            if s == OP_ENABLED:            # transition 11; option 0: the power stage off at once
                self.state = QUICK_STOP if self.quick_stop_option() else SO_DISABLED
                if self.state == SO_DISABLED:
                    self.velocity = 0      # coasting, modelled as stopped (as host_sim's model)
            elif s not in (SO_DISABLED, QUICK_STOP):
                self.state = SO_DISABLED   # transitions 7, 10
        elif cmd == "shutdown":
            if s in (SO_DISABLED, SWITCHED_ON, OP_ENABLED):
                self.state = READY
            elif s == QUICK_STOP:
                self.state = QUICK_STOP
        elif cmd == "switch on / disable operation":
            if s in (READY, OP_ENABLED):
                self.state = SWITCHED_ON
        elif cmd == "enable operation":
            if s == SWITCHED_ON:
                self.state = OP_ENABLED
            elif s == QUICK_STOP and (self.quick_stop_option() >= 5 or self.cfg.quick_stop_reenable):
                self.state = OP_ENABLED    # transition 16: options 5-8 only (CiA 402)
        if self.state == QUICK_STOP:
            self.target = 0
        return out

    def quick_stop_option(self):
        """0x605A. 0: disable the drive function at once; 1-4: slow down
        (every ramp here is --max-step per SYNC), then switch on disabled;
        5-8: slow down, then stay in quick stop active. Others: 2."""
        opt = self.od[(0x605A, 0)][1]
        return opt if opt <= 8 else 2

    def _move(self):
        running = self.state == OP_ENABLED and self.od[(0x6060, 0)][1] == 3
        goal = self.target if running else 0
        step = self.cfg.max_step
        if step <= 0:
            self.velocity = goal
        else:
            self.velocity += max(-step, min(step, goal - self.velocity))
        if self.state == QUICK_STOP and self.velocity == 0 and self.quick_stop_option() <= 4:
            self.state = SO_DISABLED       # transition 12, at standstill

    # -- process data, as mapped in 0x1600 / 0x1A00 (CiA 301 PDO mapping)
    def _mapping(self, base):
        n = min(self.od[(base, 0)][1], 8)
        return [self.od[(base, e)][1] for e in range(1, n + 1)]

    def _rpdo_decode(self, data):
        """Bytes of RPDO1 -> {index: value}; None if the DLC is short."""
        vals, off = {}, 0
        for m in self._mapping(0x1600):
            idx, bits = m >> 16, m & 0xFF
            nb = bits // 8
            if off + nb > len(data):
                return None
            raw = int.from_bytes(data[off:off + nb], "little")
            if idx == 0x60FF and raw & 0x80000000:
                raw -= 1 << 32
            vals[idx] = raw
            off += nb
        return vals

    def _tpdo_encode(self):
        self._sync_od()
        out = b""
        for m in self._mapping(0x1A00):
            idx, sub, bits = m >> 16, (m >> 8) & 0xFF, m & 0xFF
            obj = self.od.get((idx, sub), [bits // 8, 0, False])
            out += (obj[1] & ((1 << bits) - 1)).to_bytes(bits // 8, "little")
        return out

    def _tpdo_frame(self):
        cob = self.od[(0x1800, 1)][1]
        if cob & 0x80000000:
            return []                         # TPDO1 not valid
        self.tx_tpdo += 1
        return [Frame(0.0, cob & 0x7FF, self._tpdo_encode(), iface=self.cfg.iface)]

    def _actuate(self, t, vals):
        out = []
        cw = vals.get(0x6040, self.cw_last)
        tv = vals.get(0x60FF, self.target)
        out += self.controlword(t, cw)
        self.target = tv if self.state == OP_ENABLED else 0
        self.od[(0x60FF, 0)][1] = tv & 0xFFFFFFFF
        state = canlog.cia402_state(self.statusword())
        if self.cfg.stream is not None:
            # socketcan: JSON lines written as they come (a kill -9 loses at
            # most the unflushed last ones), the keys of
            # json.dumps(sort_keys=True), without its cost under TCG
            self.cfg.stream.write('{"controlword": %d, "node": %d, "state": "%s", "t": %.6f, "target": %d}\n'
                                  % (cw, self.node, state, t, tv))
            self._lines += 1
            if self._lines >= 10:         # a kill -9 loses at most the last 10
                self.cfg.stream.flush()
                self._lines = 0
        else:
            self.setpoints.append({"t": round(t, 6), "node": self.node, "controlword": cw,
                                   "target": tv, "state": state})
        return out

    # -- heartbeat consumer (0x1016): a lost producer is a fault, EMCY 0x8130
    def _consume_heartbeat(self, t, producer):
        for prod, _ in self.consumers():
            if prod == producer:
                self.hb_seen[producer] = t

    def _check_consumers(self, t):
        out = []
        for prod, sec in self.consumers():
            last = self.hb_seen.get(prod)
            if last is not None and t - last > sec:
                del self.hb_seen[prod]        # one event per loss
                out += self.fault(t, 0x8130)
        return out

    # -- frames
    def on_frame(self, t, fr):
        if self.dead or self.off or fr.rtr or fr.ext:
            return []
        n = self.node
        if fr.id == 0x000 and len(fr.data) == 2 and fr.data[1] in (0, n):
            return self._nmt(t, fr.data[0])
        if self.nmt == NMT_INIT:
            return []
        if 0x701 <= fr.id <= 0x77F and len(fr.data) == 1:
            self._consume_heartbeat(t, fr.id - 0x700)
            return []
        if fr.id == self.od[(0x1005, 0)][1] & 0x7FF:
            return self._sync(t)
        if fr.id == 0x600 + n and len(fr.data) == 8 and self.nmt != NMT_STOPPED:
            self.extra = []
            out = [(t + self.latency, self._f(0x580 + n, d)) for d in self._sdo(t, fr.data)]
            return out + self.extra
        cob = self.od[(0x1400, 1)][1]
        if fr.id == cob and not cob & 0x80000000 and self.nmt == NMT_OP:
            vals = self._rpdo_decode(fr.data)
            if vals is None:
                self.bad_rpdo += 1
                return []
            self.rx_rpdo += 1
            if self.od[(0x1400, 2)][1] >= 0xFE:          # event driven: at once
                return [(t + self.latency, f) for f in self._actuate(t, vals)]
            self.rpdo = vals                             # synchronous: next SYNC
        return []

    def _nmt(self, t, cs):
        if cs == 0x01 and self.nmt in (NMT_PREOP, NMT_STOPPED):
            self.nmt = NMT_OP
        elif cs == 0x02 and self.nmt != NMT_INIT:
            self.nmt = NMT_STOPPED
        elif cs == 0x80 and self.nmt != NMT_INIT:
            self.nmt = NMT_PREOP
        elif cs in (0x81, 0x82):
            self._reset(t, cs == 0x81)
        return []

    def _sync(self, t):
        if self.nmt != NMT_OP:
            return []
        out = []
        if self.rpdo is not None:
            vals, self.rpdo = self.rpdo, None
            out += self._actuate(t, vals)
        self._move()
        self.syncs += 1
        tt = self.od[(0x1800, 2)][1]
        if 1 <= tt <= 240 and self.syncs % tt == 0:
            out = self._tpdo_frame() + out
        return [(t + self.latency, f) if isinstance(f, Frame) else f for f in out]

    def _sdo(self, t, d):
        cmd, idx, sub = d[0], d[1] | d[2] << 8, d[3]
        head = bytes([idx & 0xFF, idx >> 8, sub])

        def abort(code):
            return [bytes([0x80]) + head + struct.pack("<I", code)]

        for (an, ai, asub, acode) in self.cfg.aborts:
            if an == self.node and ai == idx and asub == sub:
                return abort(acode)
        ccs = cmd >> 5
        obj = self.od.get((idx, sub))
        if ccs == 1:                                  # download
            if not cmd & 0x02:
                return abort(0x05040001)              # segmented: not supported here
            n = 4 - ((cmd >> 2) & 3) if cmd & 0x01 else 4
            val = int.from_bytes(d[4:4 + n], "little")
            if obj is None:
                return abort(0x06020000 if all(k[0] != idx for k in self.od) else 0x06090011)
            if not obj[2]:
                return abort(0x06010002)
            if cmd & 0x01 and n != obj[0]:
                return abort(0x06070010)
            if idx == 0x6060 and val not in (0, 3):
                return abort(0x06090030)              # only profile velocity
            obj[1] = val
            if idx == 0x1016:
                self._cons = None
            if idx == 0x6040:
                self.extra += self.controlword(t, val)
            if idx == 0x60FF:
                self.target = struct.unpack("<i", struct.pack("<I", val))[0] if self.state == OP_ENABLED else 0
            if idx == 0x1017:
                self._arm_heartbeat(t)
            return [bytes([0x60]) + head + b"\0\0\0\0"]
        if ccs == 2:                                  # upload
            if obj is None:
                return abort(0x06020000)
            self._sync_od()
            size, val = obj[0], obj[1]
            return [bytes([0x43 | ((4 - size) << 2)]) + head + struct.pack("<I", val & 0xFFFFFFFF)]
        if cmd == 0x80:
            return []                                 # master aborted: nothing to say
        return abort(0x05040001)


def parse_at(spec, what):
    """'N@MS[:CODE]' -> (node, seconds, code)."""
    try:
        node, rest = spec.split("@", 1)
        ms, _, code = rest.partition(":")
        return int(node), float(ms) * 1e-3, int(code, 16) if code else None
    except ValueError:
        raise SystemExit(f"{ME}: error: bad {what} {spec!r} (want NODE@MS[:HEXCODE])")


def parse_abort(spec):
    try:
        parts = spec.split(":")
        node, idx, sub = int(parts[0]), int(parts[1], 16), int(parts[2], 16)
        code = int(parts[3], 16) if len(parts) > 3 else 0x06090030
        return node, idx, sub, code
    except (ValueError, IndexError):
        raise SystemExit(f"{ME}: error: bad --abort {spec!r} (want NODE:HEXIDX:HEXSUB[:HEXCODE])")


class DriveSet:
    """All drives plus the scheduled events, driven by (time, frame) calls."""

    def __init__(self, cfg, t0):
        self.cfg = cfg
        self.drives = {n: Drive(n, cfg) for n in cfg.nodes}
        late = dict(parse_at(s, "--late")[:2] for s in cfg.late)
        for n, d in self.drives.items():
            if cfg.powered and n not in late:
                d.powered_before(t0)
            else:
                d.power_on(t0, cfg.boot_ms * 1e-3 + late.get(n, 0.0))
        self.events = []   # (t, seq, kind, node, code)
        for kind, specs in (("fault", cfg.fault), ("emcy", cfg.emcy), ("die", cfg.die)):
            for s in specs:
                n, when, code = parse_at(s, "--" + kind)
                if n not in self.drives:
                    raise SystemExit(f"{ME}: error: --{kind} {s}: node {n} is not simulated")
                self.events.append((t0 + when, len(self.events), kind, n, code))
        heapq.heapify(self.events)
        self.due = float("-inf")   # no timer is due before this (on_frame_at)

    def next_deadline(self):
        ds = [d.next_deadline() for d in self.drives.values()]
        ds = [d for d in ds if d is not None]
        if self.events:
            ds.append(self.events[0][0])
        return min(ds) if ds else None

    def on_time(self, t):
        out = []
        for _ in range(len(self.events)):
            if not self.events or self.events[0][0] > t:
                break
            _, _, kind, n, code = heapq.heappop(self.events)
            d = self.drives[n]
            if kind == "die":
                d.die()
            elif kind == "fault":
                out += d.fault(t, code if code is not None else 0x2310)
            else:
                out += d.warn(t, code if code is not None else 0x4210)
        for d in self.drives.values():
            out += d.on_time(t)
        dl = self.next_deadline()
        self.due = float("inf") if dl is None else dl
        return out

    def on_frame(self, t, fr):
        out = []
        for d in self.drives.values():
            out += d.on_frame(t, fr)
        return out

    def on_frame_at(self, t, fr):
        """A frame at its bus time t: the timers due up to t first, then the
        frame, as on a real drive. A process that reads its socket late (a
        starved one under TCG) still acts as the bus had it: a drive reset
        20 ms before an SDO request has booted when it reads the request,
        and the heartbeats queued in the socket are seen before the
        consumer's timeout is judged."""
        out = self.on_time(t) if t >= self.due else []
        out += self.on_frame(t, fr)
        if fr.id == 0x000 or 0x600 <= fr.id <= 0x67F:
            # a reset arms the boot-up, an SDO may change a timer: the one
            # kind of frame that can bring a deadline forward (SYNC, RPDO
            # and heartbeats only push them back), so the one that costs a
            # new look (the drives' Python is the bottleneck under TCG)
            self.due = min(self.due, self.next_deadline() or float("inf"))
        return out

    def setpoints(self):
        return sorted((s for d in self.drives.values() for s in d.setpoints),
                      key=lambda s: (s["t"], s["node"]))


def run_log(cfg):
    master = [f for f in canlog.read_log(cfg.log_in) if not canlog.is_drive_frame(f, cfg.nodes)]
    t0 = cfg.start if cfg.start is not None else (master[0].t if master else 0.0)
    t_end = (master[-1].t if master else t0) + cfg.tail_ms * 1e-3
    ds = DriveSet(cfg, t0)
    out = []
    i = 0
    for _ in range(10_000_000):        # bound: frames + timer events
        dl = ds.next_deadline()
        tm = master[i].t if i < len(master) else None
        if tm is None and (dl is None or dl > t_end):
            break
        if dl is not None and (tm is None or dl < tm) and dl <= t_end:
            out += ds.on_time(dl)
        else:
            if tm is None:
                break
            out += ds.on_frame_at(tm, master[i])
            i += 1
    else:
        raise SystemExit(f"{ME}: error: log mode did not finish (event loop bound)")
    frames = sorted((fr._replace(t=round(t, 6)) for t, fr in out), key=lambda f: f.t)
    canlog.write_log(cfg.log_out, frames, cfg.iface)
    return ds


def bus_filters(nodes):
    """Kernel receive filters (CAN_RAW_FILTER): only what a drive listens to
    (NMT, SYNC, its RPDO1 and SDO requests at the default COB-IDs, and
    heartbeats for its consumer), so that under TCG a drive process wakes
    for its own frames only."""
    f = [{"can_id": 0x000, "can_mask": 0x7FF}, {"can_id": 0x080, "can_mask": 0x7FF},
         {"can_id": 0x700, "can_mask": 0x780}]
    for n in nodes:
        f += [{"can_id": 0x200 + n, "can_mask": 0x7FF}, {"can_id": 0x600 + n, "can_mask": 0x7FF}]
    return f


class RawBus:
    """SocketCAN through the standard library's socket.AF_CAN: what
    python-can's socketcan interface does underneath, without its per-frame
    Message objects and its import time (seconds under TCG)."""
    FMT = "=IB3x8s"     # struct can_frame: can_id, can_dlc, pad, data

    def __init__(self, iface, filters):
        import socket
        self.sock = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
        flt = b"".join(struct.pack("=II", f["can_id"], f["can_mask"]) for f in filters)
        self.sock.setsockopt(socket.SOL_CAN_RAW, socket.CAN_RAW_FILTER, flt)
        # the kernel's receive time of each frame (SO_TIMESTAMPNS, 35 on
        # Linux if this Python does not name it), as CLOCK_REALTIME
        self.ts_opt = getattr(socket, "SO_TIMESTAMPNS", 35)
        self.sock.setsockopt(socket.SOL_SOCKET, self.ts_opt, 1)
        # and the count of frames the kernel dropped for want of room in
        # this socket (SO_RXQ_OVFL, 40 on Linux), for the closing summary
        self.ovfl_opt = getattr(socket, "SO_RXQ_OVFL", 40)
        self.sock.setsockopt(socket.SOL_SOCKET, self.ovfl_opt, 1)
        self.dropped = 0
        self.anc = socket.CMSG_SPACE(16) + socket.CMSG_SPACE(4)
        self.sock.bind((iface,))
        self.sock.setblocking(False)

    def send(self, cid, data):
        self.sock.send(struct.pack(self.FMT, cid, len(data), bytes(data).ljust(8, b"\0")))

    def recv(self, timeout):
        """(id, data, rtr, ext, wall time the kernel received it or None) or None."""
        import select
        import socket
        try:
            raw, anc, _, _ = self.sock.recvmsg(16, self.anc)
        except BlockingIOError:
            if timeout <= 0 or not select.select([self.sock], [], [], timeout)[0]:
                return None
            try:
                raw, anc, _, _ = self.sock.recvmsg(16, self.anc)
            except BlockingIOError:
                return None
        cid, dlc, data = struct.unpack(self.FMT, raw)
        if cid & 0x20000000:                       # CAN_ERR_FLAG
            return None
        wall = None
        for level, kind, val in anc:
            if level == socket.SOL_SOCKET and kind == self.ts_opt and len(val) >= 16:
                sec, nsec = struct.unpack("=qq", val[:16])
                wall = sec + nsec * 1e-9
            elif level == socket.SOL_SOCKET and kind == self.ovfl_opt and len(val) >= 4:
                self.dropped = struct.unpack("=I", val[:4])[0]
        ext = bool(cid & 0x80000000)
        return (cid & (0x1FFFFFFF if ext else 0x7FF), data[:min(dlc, 8)], bool(cid & 0x40000000), ext, wall)

    def shutdown(self):
        self.sock.close()


class PythonCanBus:
    """The same three calls on python-can's socketcan interface."""

    def __init__(self, iface, filters):
        import can
        self.can = can
        self.bus = can.Bus(interface="socketcan", channel=iface, receive_own_messages=False,
                           can_filters=filters)
        self.dropped = None     # python-can does not report the socket's drops

    def send(self, cid, data):
        self.bus.send(self.can.Message(arbitration_id=cid, data=data, is_extended_id=False))

    def recv(self, timeout):
        m = self.bus.recv(timeout=timeout)
        if m is None or m.is_error_frame:
            return None
        return (m.arbitration_id, bytes(m.data), m.is_remote_frame, m.is_extended_id, m.timestamp or None)

    def shutdown(self):
        self.bus.shutdown()


def warm_up(cfg, rounds=300):
    """Run the drives' whole code path once off the bus (boot, SDO, the
    CiA 402 enable sequence, SYNC + RPDO1 cycles, the frame packing) before
    announcing readiness. Under TCG the first run of each path in the
    interpreter is translated first and costs tens of milliseconds: more
    than the master's TPDO timeout, if it happened on the bus."""
    import copy
    wc = copy.copy(cfg)
    wc.late, wc.fault, wc.emcy, wc.die, wc.aborts = [], [], [], [], []
    wc.powered, wc.boot_ms = False, 0.0
    wc.stream = open(os.devnull, "w") if cfg.stream is not None else None
    ds = DriveSet(wc, 0.0)
    t = 0.0
    out = ds.on_time(t)

    def feed(cid, data):
        raw = struct.pack(RawBus.FMT, cid, len(data), bytes(data).ljust(8, b"\0"))
        c, dlc, d = struct.unpack(RawBus.FMT, raw)
        return ds.on_frame(t, Frame(t, c & 0x7FF, d[:dlc]))
    for n in cfg.nodes:
        out += feed(0x000, [0x81, n])
    t += 0.05
    out += ds.on_time(t)
    for n in cfg.nodes:
        out += feed(0x600 + n, [0x2F, 0x60, 0x60, 0, 3, 0, 0, 0])
        out += feed(0x600 + n, [0x2B, 0x17, 0x10, 0, 50, 0, 0, 0])
        out += feed(0x000, [0x01, n])
    for k in range(rounds):
        t += 0.01
        cw = (0x06, 0x07)[k] if k < 2 else (0x0F if k < rounds - 20 else 0x02)
        for n in cfg.nodes:
            out += feed(0x200 + n, struct.pack("<Hi", cw, 100 * n))
        out += feed(0x080, b"")
        out += feed(0x77F, [0x05])
        out += ds.on_time(t)
    for _, fr in out:
        struct.pack(RawBus.FMT, fr.id, len(fr.data), bytes(fr.data).ljust(8, b"\0"))
    if wc.stream is not None:
        wc.stream.close()
    return len(out)


def run_socketcan(cfg):
    filters = bus_filters(cfg.nodes)
    bus = PythonCanBus(cfg.can, filters) if cfg.python_can else RawBus(cfg.can, filters)
    warm_up(cfg)
    stop = {"now": False}

    def on_signal(signum, frame):
        stop["now"] = True
    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    t0 = time.monotonic()
    ds = DriveSet(cfg, t0)
    pending = []   # heap of (due, seq, Frame)
    seq = 0
    end = t0 + cfg.duration if cfg.duration else None
    if cfg.ready_file:
        with open(cfg.ready_file, "w") as f:
            f.write(f"{os.getpid()}\n")
    sent = rx = 0
    # wall clock (the kernel's receive stamps) to this loop's monotonic one;
    # the guest runs no clock adjustment, so the offset holds
    wall_off = time.time() - time.monotonic()
    last_t = t0   # bus times handed to the drives never go back
    last_rx = t0
    late = [0.0, 0, 0.0]   # the latest read: how late, which frame, when
    msg = None
    try:
        for _ in range(1 << 40):       # bound: SIGTERM / --duration end it long before
            if stop["now"]:
                break
            # what is already queued first (bounded), each frame at its bus
            # time with the timers due before it: a late read still sees the
            # bus as it was (DriveSet.on_frame_at)
            for _ in range(64):
                if msg is None:
                    msg = bus.recv(0.0)
                if msg is None:
                    break
                rx += 1
                now = last_rx = time.monotonic()
                tb = now if msg[4] is None else min(now, msg[4] - wall_off)
                if now - tb > late[0]:      # for the summary: how far behind the bus
                    late[:] = [now - tb, msg[0], tb - t0]
                last_t = max(last_t, tb)
                for due, o in ds.on_frame_at(last_t, Frame(last_t, msg[0], msg[1], msg[2], msg[3])):
                    heapq.heappush(pending, (due, seq, o))
                    seq += 1
                msg = None
            now = time.monotonic()
            if end is not None and now >= end:
                break
            if cfg.idle_exit and rx and now - last_rx >= cfg.idle_exit:
                break       # the bus has gone quiet, and all of it is read
            last_t = max(last_t, now)
            for due, fr in ds.on_time(now):
                heapq.heappush(pending, (due, seq, fr))
                seq += 1
            while pending and pending[0][0] <= now:
                _, _, fr = heapq.heappop(pending)
                bus.send(fr.id, fr.data)
                sent += 1
            waits = [0.05]
            dl = ds.next_deadline()
            if dl is not None:
                waits.append(dl - now)
            if pending:
                waits.append(pending[0][0] - now)
            if end is not None:
                waits.append(end - now)
            if cfg.idle_exit and rx:
                waits.append(last_rx + cfg.idle_exit - now)
            msg = bus.recv(max(0.0, min(waits)))
    finally:
        bus.shutdown()
    drops = "" if bus.dropped is None else f", dropped {bus.dropped}"
    drops += f", read up to {late[0] * 1e3:.0f} ms late ({late[1]:03X} at {late[2]:.2f} s)"
    print(f"sim_drives: nodes {','.join(map(str, cfg.nodes))}: rx {rx} frames{drops}, tx {sent}, "
          + ", ".join(f"node {n} {d.nmt}/{canlog.cia402_state(d.statusword())} "
                      f"rpdo {d.rx_rpdo} tpdo {d.tx_tpdo}" for n, d in ds.drives.items()),
          file=sys.stderr)
    return ds


def _parse(argv):
    p = argparse.ArgumentParser(description="simulated CiA 402 drives (profile velocity)")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--can", help="SocketCAN interface (socket.AF_CAN; --python-can for python-can)")
    g.add_argument("--log-in", help="master candump -L log to answer (log mode)")
    p.add_argument("--log-out", help="log mode: write the drives' frames here")
    p.add_argument("--nodes", default="1,2,3")
    p.add_argument("--python-can", action="store_true",
                   help="open the bus with python-can's socketcan interface instead of socket.AF_CAN")
    p.add_argument("--iface", default="can0", help="interface name written in log mode")
    p.add_argument("--boot-ms", type=float, default=0.0, help="power-on to boot-up")
    p.add_argument("--reset-ms", type=float, default=20.0, help="NMT reset to boot-up")
    p.add_argument("--heartbeat-ms", type=int, default=100, help="used while 0x1017 is 0")
    p.add_argument("--latency-us", type=float, default=None,
                   help="answer delay (+20 us * node); default 300 in log mode, 0 (at once) on a bus")
    p.add_argument("--max-step", type=int, default=0, help="velocity change per SYNC, 0: immediate")
    p.add_argument("--quick-stop-reenable", action="store_true",
                   help="allow enable operation out of quick stop active whatever 0x605A says")
    p.add_argument("--late", action="append", default=[], metavar="N@MS",
                   help="switch node N on MS after the start (deaf and silent until then)")
    p.add_argument("--powered", action="store_true",
                   help="the drives (but --late ones) were on before the start: pre-operational, no boot-up frame")
    p.add_argument("--fault", action="append", default=[], metavar="N@MS[:CODE]")
    p.add_argument("--emcy", action="append", default=[], metavar="N@MS[:CODE]")
    p.add_argument("--die", action="append", default=[], metavar="N@MS")
    p.add_argument("--abort", action="append", default=[], metavar="N:IDX:SUB[:CODE]")
    p.add_argument("--start", type=float, help="log mode: power-on time stamp (default: first master frame)")
    p.add_argument("--tail-ms", type=float, default=0.0, help="log mode: keep running after the last master frame")
    p.add_argument("--duration", type=float, default=0.0, help="socketcan: stop after N s (0: on SIGTERM)")
    p.add_argument("--idle-exit", type=float, default=0.0, metavar="S",
                   help="socketcan: stop once no frame came for S s after the first (0: never); "
                        "a process that reads late still reads all it was sent")
    p.add_argument("--ready-file", help="socketcan: write the pid here once the bus is open")
    p.add_argument("--setpoints", help="write decoded setpoints, one JSON line per SYNC and node")
    cfg = p.parse_args(argv)
    return p, cfg


def parse_config(argv=None):
    """The command line as the drive set's configuration (exits 2 on bad
    arguments, as argparse does)."""
    p, cfg = _parse(argv)
    try:
        cfg.nodes = [int(x) for x in cfg.nodes.split(",")]
    except ValueError:
        p.error("--nodes wants a comma-separated list of node ids")
    if any(not 1 <= n <= 127 for n in cfg.nodes):
        p.error("node ids are 1..127")
    cfg.aborts = [parse_abort(s) for s in cfg.abort]
    if cfg.latency_us is None:
        cfg.latency_us = 300.0 if cfg.log_in else -1.0
    cfg.stream = None
    if cfg.log_in and not cfg.log_out:
        p.error("--log-in needs --log-out")
    return cfg


def main(argv=None):
    cfg = parse_config(argv)
    try:
        cfg.stream = open(cfg.setpoints, "w") if cfg.setpoints and cfg.can else None
        ds = run_log(cfg) if cfg.log_in else run_socketcan(cfg)
    except canlog.LogError as e:
        print(e, file=sys.stderr)
        return 2
    except OSError as e:
        print(f"{ME}: error: {e}", file=sys.stderr)
        return 2
    if cfg.stream is not None:
        cfg.stream.close()
    elif cfg.setpoints:
        with open(cfg.setpoints, "w") as f:
            for s in ds.setpoints():
                f.write(json.dumps(s, sort_keys=True) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
