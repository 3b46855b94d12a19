"""The DBC export decodes frames built by hand, as candump shows them."""
from __future__ import annotations

import struct
from pathlib import Path

import cantools
import pytest

from robutt_gen import dbc, robot
from robutt_gen.diag import Diagnostics

MARMOT = Path(__file__).resolve().parents[2] / "knowledge" / "marmot"


@pytest.fixture(scope="module")
def db():
    d = Diagnostics()
    rb = robot.load_robot(MARMOT, d)
    assert rb is not None, d.items
    return cantools.database.load_string(dbc.export_dbc(rb), "dbc")


def test_rpdo_built_by_hand_decodes(db):
    # candump: 202#0F002EFBFFFF  (controlword 0x000F, target velocity -1234 rpm)
    data = struct.pack("<Hi", 0x000F, -1234)
    assert data.hex().upper() == "0F002EFBFFFF"
    out = db.decode_message(0x202, data)
    assert out["target_velocity"] == -1234
    assert str(out["controlword"]) == "enable_operation"
    assert db.get_message_by_frame_id(0x202).get_signal_by_name("target_velocity").unit == "rpm"


def test_quick_stop_and_tpdo(db):
    assert str(db.decode_message(0x203, bytes.fromhex("020000000000"))["controlword"]) == "quick_stop"
    out = db.decode_message(0x181, struct.pack("<Hi", 0x0237, 565))
    assert out == {"statusword": 0x0237, "velocity_actual": 565}


def test_service_frames(db):
    assert str(db.decode_message(0x77F, b"\x05")["nmt_state"]) == "operational"
    assert str(db.decode_message(0x701, b"\x00")["nmt_state"]) == "boot_up"
    nmt = db.decode_message(0x000, bytes([0x81, 2]))
    assert str(nmt["nmt_command"]) == "reset_node" and nmt["nmt_node"] == 2
    emcy = db.decode_message(0x082, bytes.fromhex("1023010000000000"))
    assert emcy["error_code"] == 0x2310 and emcy["error_register"] == 1
    sdo = db.decode_message(0x601, bytes.fromhex("2B17100032000000"))
    assert (str(sdo["command"]), sdo["index"], sdo["subindex"], sdo["data"]) == ("download_2", 0x1017, 0, 50)
    abort = db.decode_message(0x583, bytes.fromhex("8083600030000906"))
    assert str(abort["command"]) == "abort" and abort["data"] == 0x06090030


def test_every_frame_is_described(db):
    ids = sorted(m.frame_id for m in db.messages)
    expect = [0x000, 0x080, 0x77F]
    for n in (1, 2, 3):
        expect += [0x080 + n, 0x180 + n, 0x200 + n, 0x580 + n, 0x600 + n, 0x700 + n]
    assert ids == sorted(expect)
    assert db.get_message_by_frame_id(0x080).length == 0
    assert db.get_message_by_frame_id(0x080).cycle_time == 10


def test_the_dbc_carries_the_bit_rate(db):
    # robot.xml canopen/bitrate, as the DBC network attribute "Baudrate"
    assert len(db.buses) == 1 and db.buses[0].baudrate == 1000000
    assert db.dbc.attributes["Baudrate"].value == 1000000
