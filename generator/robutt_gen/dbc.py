"""Export the CAN frames of a robot description as a DBC file (cantools).

So that users can decode `candump -L` logs of a Robutt robot in their own
tools: NMT, SYNC, each drive's RPDO1 / TPDO1 (from the robot's PDO
mapping), EMCY, heartbeat and expedited SDO frames, the master's
heartbeat, and the bus bit rate (robot.xml canopen/bitrate, as the DBC
attribute "Baudrate"). Built with cantools' database API, then dumped:
pure, no I/O.
Frame reference: docs/can-protocol.md.
"""
from __future__ import annotations

from cantools.database import Message, Signal
from cantools.database.can import Bus, Database, Node
from cantools.database.can.formats.dbc.dbc_specifics import DbcSpecifics
from cantools.database.conversion import BaseConversion

NMT_STATES = {0: "boot_up", 4: "stopped", 5: "operational", 127: "pre_operational"}
NMT_COMMANDS = {1: "start", 2: "stop", 128: "enter_pre_operational", 129: "reset_node",
                130: "reset_communication"}
SDO_COMMANDS = {0x23: "download_4", 0x27: "download_3", 0x2B: "download_2", 0x2F: "download_1",
                0x40: "upload", 0x43: "upload_4", 0x47: "upload_3", 0x4B: "upload_2", 0x4F: "upload_1",
                0x60: "download_ok", 0x80: "abort"}
CONTROLWORDS = {0x0000: "disable_voltage", 0x0002: "quick_stop", 0x0006: "shutdown",
                0x0007: "switch_on", 0x000F: "enable_operation", 0x0080: "fault_reset"}
KNOWN = {  # (index, subindex): (signal name, signed, unit, choices)
    (0x6040, 0): ("controlword", False, "", CONTROLWORDS),
    (0x60FF, 0): ("target_velocity", True, None, None),
    (0x6041, 0): ("statusword", False, "", None),
    (0x606C, 0): ("velocity_actual", True, None, None),
}


def _conv(choices):
    return BaseConversion.factory(scale=1, offset=0, choices=choices, is_float=False) if choices else None


def _sig(name, start, length, signed=False, unit=None, choices=None, receivers=None, comment=None):
    return Signal(name=name, start=start, length=length, byte_order="little_endian", is_signed=signed,
                  conversion=_conv(choices), unit=unit, receivers=receivers or [], comment=comment)


def _unit(robot) -> str:
    return robot.velocity_unit


def _pdo_signals(robot, pdo, receiver):
    sigs, bit = [], 0
    for m in pdo.maps:
        name, signed, unit, choices = KNOWN.get((m.index, m.subindex), (m.name, False, "", None))
        if unit is None:
            unit = _unit(robot)
        sigs.append(_sig(name, bit, m.bits, signed, unit or None, choices, [receiver],
                         f"object 0x{m.index:04X}:{m.subindex}"))
        bit += m.bits
    return sigs


def export_dbc(robot) -> str:
    """DBC text for a robutt_gen.robot.Robot."""
    master = "master"
    drives = [w.name for w in robot.wheels]
    msgs = [
        Message(0x000, "NMT", 2, [
            _sig("nmt_command", 0, 8, choices=NMT_COMMANDS, receivers=drives),
            _sig("nmt_node", 8, 8, receivers=drives, comment="0 = all nodes"),
        ], senders=[master], comment="NMT node control, master to drives"),
        Message(0x080, "SYNC", 0, [], senders=[master], cycle_time=robot.control_period,
                comment="SYNC once per control period"),
        Message(0x700 + robot.master_node_id, "MASTER_HEARTBEAT", 1, [
            _sig("nmt_state", 0, 7, choices=NMT_STATES, receivers=drives),
        ], senders=[master], cycle_time=robot.master_hb, comment="heartbeat of the Robutt master"),
    ]
    for w in robot.wheels:
        n, up = w.node_id, w.name.upper()
        msgs += [
            Message(robot.rpdo.cob_base + n, f"RPDO1_{up}", robot.rpdo.dlc,
                    _pdo_signals(robot, robot.rpdo, w.name), senders=[master],
                    cycle_time=robot.control_period, comment=f"setpoints to drive {n}"),
            Message(robot.tpdo.cob_base + n, f"TPDO1_{up}", robot.tpdo.dlc,
                    _pdo_signals(robot, robot.tpdo, master), senders=[w.name],
                    cycle_time=robot.control_period, comment=f"feedback of drive {n} after each SYNC"),
            Message(0x080 + n, f"EMCY_{up}", 8, [
                _sig("error_code", 0, 16, receivers=[master]),
                _sig("error_register", 16, 8, receivers=[master]),
                _sig("manufacturer", 24, 40, receivers=[master]),
            ], senders=[w.name], comment=f"emergency of drive {n}"),
            Message(0x700 + n, f"HEARTBEAT_{up}", 1, [
                _sig("nmt_state", 0, 7, choices=NMT_STATES, receivers=[master]),
            ], senders=[w.name], cycle_time=robot.drive_hb, comment=f"heartbeat / boot-up of drive {n}"),
            Message(0x600 + n, f"SDO_REQUEST_{up}", 8, [
                _sig("command", 0, 8, choices=SDO_COMMANDS, receivers=[w.name]),
                _sig("index", 8, 16, receivers=[w.name]),
                _sig("subindex", 24, 8, receivers=[w.name]),
                _sig("data", 32, 32, receivers=[w.name]),
            ], senders=[master], comment=f"expedited SDO, master to drive {n}"),
            Message(0x580 + n, f"SDO_RESPONSE_{up}", 8, [
                _sig("command", 0, 8, choices=SDO_COMMANDS, receivers=[master]),
                _sig("index", 8, 16, receivers=[master]),
                _sig("subindex", 24, 8, receivers=[master]),
                _sig("data", 32, 32, receivers=[master], comment="value, or the abort code"),
            ], senders=[w.name], comment=f"SDO answer of drive {n}"),
        ]
    nodes = [Node(master, comment="Robutt CANopen master")] + [
        Node(w.name, comment=f"CiA 402 drive, node {w.node_id}, wheel at {w.angle:g} deg") for w in robot.wheels]
    # the bit rate of robot.xml, written as the DBC network attribute "Baudrate"
    db = Database(messages=msgs, nodes=nodes, buses=[Bus("robutt", baudrate=robot.bitrate)], version="",
                  dbc_specifics=DbcSpecifics())
    return db.as_dbc_string()
