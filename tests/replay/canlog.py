"""canlog.py - candump -L logs and CANopen frames in words.

Shared by the replay tools (tests/replay/) and the simulated drives
(tests/integration/sim_drives.py). Standard library only, so that it runs
with the host's or the guest's python3 and inside the .venv alike.

Log format (can-utils `candump -L`): one frame a line,
    (1700000000.123456) can0 123#DEADBEEF
    (1700000000.123456) can0 7FF#R          remote frame
Identifiers of 3 hex digits are 11-bit, of 8 digits 29-bit. CAN FD (##) is
rejected: Robutt is classic CAN.
"""
import re
import struct
from typing import List, NamedTuple, Optional


class Frame(NamedTuple):
    t: float            # seconds (candump time stamp)
    id: int
    data: bytes
    rtr: bool = False
    ext: bool = False
    iface: str = "can0"

    @property
    def dlc(self) -> int:
        return len(self.data)


class LogError(Exception):
    """A malformed log line; str() reads `file:line: error: ...`."""


_LINE = re.compile(r"^\((\d+\.\d+)\)\s+(\S+)\s+([0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})#(R\d?|[0-9A-Fa-f]*)$")


def parse_line(text: str, where: str = "<log>") -> Optional[Frame]:
    """One candump -L line to a Frame (None for blank and # comment lines)."""
    s = text.strip()
    if not s or s.startswith("#"):
        return None
    m = _LINE.match(s)
    if not m:
        raise LogError(f"{where}: error: not a candump -L classic CAN frame: {s!r}")
    stamp, iface, ident, payload = m.groups()
    ext = len(ident) == 8
    cid = int(ident, 16)
    if (not ext and cid > 0x7FF) or cid > 0x1FFFFFFF:
        raise LogError(f"{where}: error: identifier {ident} out of range")
    if payload.startswith("R"):
        n = int(payload[1:]) if len(payload) > 1 else 0
        return Frame(float(stamp), cid, bytes(n), True, ext, iface)
    if len(payload) % 2 or len(payload) > 16:
        raise LogError(f"{where}: error: payload {payload!r} is not 0..8 whole bytes")
    return Frame(float(stamp), cid, bytes.fromhex(payload), False, ext, iface)


def read_log(path: str) -> List[Frame]:
    frames = []
    with open(path, encoding="ascii", errors="replace") as f:
        for n, line in enumerate(f, 1):
            fr = parse_line(line, f"{path}:{n}")
            if fr is not None:
                frames.append(fr)
    return frames


def format_line(fr: Frame, iface: Optional[str] = None) -> str:
    ident = f"{fr.id:08X}" if fr.ext else f"{fr.id:03X}"
    payload = ("R" + (str(fr.dlc) if fr.dlc else "")) if fr.rtr else fr.data.hex().upper()
    return f"({fr.t:.6f}) {iface or fr.iface} {ident}#{payload}"


def write_log(path: str, frames, iface: Optional[str] = None) -> None:
    import os
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="ascii") as f:
        for fr in frames:
            f.write(format_line(fr, iface) + "\n")
    os.replace(tmp, path)


# ---- CANopen (CiA 301 / CiA 402) in words ------------------------------

NMT_CS = {0x01: "start", 0x02: "stop", 0x80: "enter pre-operational",
          0x81: "reset node", 0x82: "reset communication"}
HB_STATE = {0x00: "boot-up", 0x04: "stopped", 0x05: "operational", 0x7F: "pre-operational"}
SDO_ABORTS = {
    0x05040000: "SDO protocol timed out", 0x05040001: "command specifier not valid",
    0x06010000: "unsupported access", 0x06010002: "attempt to write a read-only object",
    0x06020000: "object does not exist", 0x06040041: "object cannot be mapped",
    0x06070010: "data type does not match", 0x06090011: "sub-index does not exist",
    0x06090030: "value range exceeded", 0x08000000: "general error",
    0x08000020: "data cannot be stored", 0x08000022: "data cannot be stored in this state",
}
EMCY_CODES = {0x0000: "error reset or no error", 0x1000: "generic error",
              0x2310: "continuous over-current", 0x3210: "DC link over-voltage",
              0x4210: "excess temperature", 0x5530: "EEPROM", 0x7300: "sensor",
              0x8130: "life guard or heartbeat error", 0x8611: "following error",
              0xFF00: "manufacturer specific"}


def cia402_state(sw: int) -> str:
    """Statusword to the CiA 402 state name (masks of CiA 402 table 30)."""
    if sw & 0x4F == 0x00:
        return "not ready to switch on"
    if sw & 0x4F == 0x40:
        return "switch on disabled"
    if sw & 0x6F == 0x21:
        return "ready to switch on"
    if sw & 0x6F == 0x23:
        return "switched on"
    if sw & 0x6F == 0x27:
        return "operation enabled"
    if sw & 0x6F == 0x07:
        return "quick stop active"
    if sw & 0x4F == 0x0F:
        return "fault reaction active"
    if sw & 0x4F == 0x08:
        return "fault"
    return "unknown state"


def cia402_command(cw: int) -> str:
    """Controlword to the device control command it encodes (CiA 402 table 28)."""
    if cw & 0x80:
        return "fault reset"
    if cw & 0x02 == 0:
        return "disable voltage"
    if cw & 0x06 == 0x02:
        return "quick stop"
    if cw & 0x07 == 0x06:
        return "shutdown"
    if cw & 0x0F == 0x07:
        return "switch on / disable operation"
    if cw & 0x0F == 0x0F:
        return "enable operation"
    return "unknown command"


def _sdo_payload(cmd: int, data: bytes) -> str:
    n = 4 - ((cmd >> 2) & 3) if cmd & 0x01 else 4
    raw = data[4:4 + n]
    val = int.from_bytes(raw, "little")
    return f"{val} (0x{val:0{2 * n}X}, {n} byte{'s' if n > 1 else ''})"


def describe(fr: Frame) -> str:
    """The frame in words, e.g. 'RPDO1 node 2: controlword 0x000F (enable
    operation), target velocity -120'."""
    d, cid = fr.data, fr.id
    if fr.ext:
        return f"29-bit frame 0x{cid:08X} [{fr.dlc}] {d.hex().upper()}"
    if fr.rtr:
        return f"remote request 0x{cid:03X}"
    fn, node = cid & 0x780, cid & 0x7F
    if cid == 0x000:
        if len(d) != 2:
            return f"NMT with bad length {len(d)}"
        who = "all nodes" if d[1] == 0 else f"node {d[1]}"
        return f"NMT {NMT_CS.get(d[0], f'command 0x{d[0]:02X}')}: {who}"
    if cid == 0x080:
        return "SYNC" + (f" counter {d[0]}" if d else "")
    if fn == 0x080 and node:
        if len(d) < 3:
            return f"EMCY node {node} with bad length {len(d)}"
        code = d[0] | d[1] << 8
        return (f"EMCY node {node}: error 0x{code:04X} ({EMCY_CODES.get(code, 'unlisted')}), "
                f"register 0x{d[2]:02X}, vendor {d[3:].hex().upper() or '-'}")
    if fn in (0x180, 0x200):
        kind = "TPDO1" if fn == 0x180 else "RPDO1"
        if len(d) != 6:
            return f"{kind} node {node} [{len(d)}] {d.hex().upper()} (expected 6 bytes)"
        word, vel = struct.unpack("<Hi", d)
        if fn == 0x180:
            return (f"TPDO1 node {node}: statusword 0x{word:04X} ({cia402_state(word)}), "
                    f"velocity actual {vel}")
        return (f"RPDO1 node {node}: controlword 0x{word:04X} ({cia402_command(word)}), "
                f"target velocity {vel}")
    if fn in (0x580, 0x600) and node:
        side = "request to" if fn == 0x600 else "answer from"
        if len(d) != 8:
            return f"SDO {side} node {node} with bad length {len(d)}"
        cmd, idx, sub = d[0], d[1] | d[2] << 8, d[3]
        obj = f"0x{idx:04X}:{sub:02X}"
        ccs = cmd >> 5
        if cmd == 0x80:
            code = int.from_bytes(d[4:8], "little")
            return (f"SDO abort {side} node {node}: {obj} code 0x{code:08X} "
                    f"({SDO_ABORTS.get(code, 'unlisted')})")
        if fn == 0x600 and ccs == 1:
            return f"SDO download request to node {node}: {obj} = {_sdo_payload(cmd, d)}"
        if fn == 0x600 and ccs == 2:
            return f"SDO upload request to node {node}: {obj}"
        if fn == 0x580 and ccs == 3:
            return f"SDO download confirmed by node {node}: {obj}"
        if fn == 0x580 and ccs == 2:
            return f"SDO upload answer from node {node}: {obj} = {_sdo_payload(cmd, d)}"
        return f"SDO {side} node {node}: command 0x{cmd:02X} {obj}"
    if fn == 0x700 and node:
        if len(d) != 1:
            return f"heartbeat node {node} with bad length {len(d)}"
        st = d[0] & 0x7F
        return ("boot-up node %d" % node) if st == 0 else \
            f"heartbeat node {node}: {HB_STATE.get(st, f'state 0x{st:02X}')}"
    return f"frame 0x{cid:03X} [{fr.dlc}] {d.hex().upper()}"


def is_master_frame(fr: Frame) -> bool:
    """Frames a CANopen master sends: NMT, SYNC, RPDO1..4 (0x200-0x57F), SDO requests."""
    if fr.ext:
        return False
    if fr.id in (0x000, 0x080):
        return True
    fn, node = fr.id & 0x780, fr.id & 0x7F
    return node != 0 and fn in (0x200, 0x300, 0x400, 0x500, 0x600)


DRIVE_FUNCTIONS = (0x080, 0x180, 0x280, 0x380, 0x480, 0x580, 0x700)


def is_drive_frame(fr: Frame, nodes) -> bool:
    """Frames the drives `nodes` send: EMCY, TPDO1..4, SDO answers, heartbeat."""
    if fr.ext or fr.id == 0x080:
        return False
    return fr.id & 0x7F in nodes and fr.id & 0x780 in DRIVE_FUNCTIONS
