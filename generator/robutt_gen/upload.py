"""robutt-gen upload: send a knowledge image (.rbk) to the controller over
CAN, the CiA 302-3 way, with the third-party `canopen` package (no protocol
of our own): clear the free slot (0x1F51 = 3), write the image into program
data 0x1F50 (block transfer by default, segmented with --segmented), start
(0x1F51 = 1), then read the software identification 0x1F56 back until it
is the image's fingerprint (the controller activates a new image at its
next control step) and the flash status 0x1F57.

The controller's objects and abort codes: docs/knowledge-download.md.
--no-clear skips the clear: a board whose erase stalls its CPU refuses one
while the robot drives, so there the slot is cleared with the robot stopped
(0x1F51 = 3, written by any SDO client) and the
image sent later with --no-clear.
Exit codes: 0 done, 1 bus or file trouble (nothing known to have changed),
2 the controller refused the image (its old knowledge keeps driving).
"""
from __future__ import annotations

import struct
import sys
import time
from pathlib import Path

PROGRAM_DATA = 0x1F50
PROGRAM_CONTROL = 0x1F51
SOFTWARE_ID = 0x1F56
FLASH_STATUS = 0x1F57
CTRL_START = 1
CTRL_CLEAR = 3

# What the controller means by each abort it sends (rb_kb_download.h).
ABORTS = {
    0x05030000: "toggle bit not alternated",
    0x05040000: "SDO protocol timed out",
    0x05040001: "command specifier not valid",
    0x05040003: "invalid block sequence number",
    0x05040004: "block CRC error (the image was damaged on the bus)",
    0x06040043: "the image is for a different robot description (a different robot needs a reflash)",
    0x06040047: "the base needs more than this controller's build reserves (a count above one of its "
                "RB_CFG_MAX_* maxima; 0x1F57 says which): a build with larger maxima needs a reflash",
    0x06060000: "the controller's flash failed",
    0x06070010: "length not as announced",
    0x06070012: "the image is larger than a flash slot",
    0x08000020: "not a valid knowledge image",
    0x08000021: "refused by the controller (local control)",
    0x08000022: "not now: an activation is pending (try again), or an erase would stall the driving "
                "robot (clear with the robot stopped, then upload --no-clear)",
}

def image_fingerprint(data: bytes):
    """The fingerprint the image header carries (rb_kb_image_header_t, as
    image.HEADER unpacks it), or None if the file is too short for one:
    the controller then judges the image alone."""
    from .image import HEADER
    if len(data) < HEADER.size:
        return None
    return HEADER.unpack_from(data)[7]


def answer_filter(node_id: int) -> list:
    """python-can receive filters for the node's SDO answers (0x580 + id,
    standard frames), all this tool reads: on SocketCAN the kernel drops
    the rest, so a bus busy with PDOs (a driving robot: hundreds of
    frames a second) does not wake Python for each of them."""
    return [{"can_id": 0x580 + node_id, "can_mask": 0x7FF, "extended": False}]


def _abort_text(code: int) -> str:
    return f"SDO abort 0x{code:08X} ({ABORTS.get(code, 'not a code this controller sends')})"


def upload(path: str, iface: str, node_id: int, segmented: bool, timeout: float,
           interface: str = "socketcan", clear: bool = True) -> int:
    import can
    import canopen
    from canopen.sdo.exceptions import SdoAbortedError, SdoCommunicationError

    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        print(f"{path}: error: cannot read the image: {exc.strerror}", file=sys.stderr)
        return 1
    if not data:
        print(f"{path}: error: the image is empty", file=sys.stderr)
        return 1
    want = image_fingerprint(data)
    net = canopen.Network()
    try:
        net.connect(interface=interface, channel=iface, can_filters=answer_filter(node_id))
    except (OSError, ValueError, can.CanError) as exc:
        print(f"robutt-gen upload: error: cannot open CAN interface {iface}: {exc}", file=sys.stderr)
        return 1
    try:
        node = canopen.RemoteNode(node_id, canopen.ObjectDictionary())  # raw indexes, no EDS
        net.add_node(node)
        sdo = node.sdo
        sdo.RESPONSE_TIMEOUT = timeout  # an erase on the board stalls it (docs)
        t0 = time.monotonic()
        mode = "segmented" if segmented else "block"
        try:
            if clear:
                sdo.download(PROGRAM_CONTROL, 1, bytes([CTRL_CLEAR]))
            with sdo.open(PROGRAM_DATA, 1, "wb", size=len(data), block_transfer=not segmented,
                          force_segment=segmented) as f:
                f.write(data)
            t_data = time.monotonic() - t0
            sdo.download(PROGRAM_CONTROL, 1, bytes([CTRL_START]))
            got = None
            deadline = time.monotonic() + 2.0
            while time.monotonic() < deadline:
                got = struct.unpack("<I", sdo.upload(SOFTWARE_ID, 1))[0]
                if want is None or got == want:
                    break
                time.sleep(0.01)
            status = struct.unpack("<I", sdo.upload(FLASH_STATUS, 1))[0]
        except SdoAbortedError as exc:
            print(f"{path}: error: node {node_id} refused the image: {_abort_text(exc.code)}",
                  file=sys.stderr)
            return 2
        except SdoCommunicationError as exc:
            print(f"robutt-gen upload: error: no answer from node {node_id} on {iface}: {exc}",
                  file=sys.stderr)
            return 1
        if want is not None and got != want:
            print(f"{path}: error: node {node_id} still runs fingerprint 0x{got:08X}, "
                  f"not the image's 0x{want:08X}", file=sys.stderr)
            return 2
        print(f"{path}: {len(data)} bytes to node {node_id} on {iface} by {mode} transfer "
              f"in {t_data:.3f} s; 0x1F56 = 0x{got:08X}, 0x1F57 = 0x{status:08X}")
        return 0
    finally:
        net.disconnect()


def cmd_upload(args) -> int:
    return upload(args.image, args.can, args.node, args.segmented, args.timeout, args.interface,
                  clear=not args.no_clear)


def _node(text: str) -> int:
    import argparse
    try:
        n = int(text, 0)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a node id: {text}") from None
    if not 1 <= n <= 127:
        raise argparse.ArgumentTypeError(f"node id {n} outside 1..127")
    return n


def register_cli(register) -> None:
    def setup(p):
        p.add_argument("image", help="knowledge image (robutt-gen pack)")
        p.add_argument("--can", required=True, metavar="IFACE", help="CAN interface (SocketCAN: can0, vcan0)")
        p.add_argument("--node", type=_node, default=127,
                       help="the controller's node id (robot.xml master_node_id; default 127)")
        p.add_argument("--segmented", action="store_true", help="segmented instead of block transfer")
        p.add_argument("--timeout", type=float, default=5.0,
                       help="seconds to wait for each SDO answer (an erase on the board takes up to 2 s)")
        p.add_argument("--interface", default="socketcan", help="python-can interface (default socketcan)")
        p.add_argument("--no-clear", action="store_true",
                       help="skip 0x1F51 = 3 (clear): the free slot was cleared before, with the robot "
                            "stopped (a single-bank STM32F4 refuses an erase while it drives)")
        p.set_defaults(fn=cmd_upload)

    register("upload", "send a knowledge image to the controller over CAN (CiA 302-3, canopen)", setup)
