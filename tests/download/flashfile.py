"""Write robutt-sim's flash file (host_sim/hs_flash_file.h) with images in
its slots, the way the controller's store lays them out
(firmware/include/rb_kb_store.h): per slot, a 16-byte record (magic "RBKS",
sequence, length, CRC-16/XMODEM of those 12 bytes) padded to 32 bytes, then
the image; everything else erased (0xFF)."""
from __future__ import annotations

import binascii
import struct

SECTOR = 128 * 1024
SIZE = 2 * SECTOR
RECORD = 32
MAGIC = 0x534B4252  # "RBKS"


def record(seq: int, length: int) -> bytes:
    head = struct.pack("<III", MAGIC, seq & 0xFFFFFFFF, length)
    return head + struct.pack("<I", binascii.crc_hqx(head, 0))


def write(path, slots) -> None:
    """slots: {slot index: (seq, image bytes)}."""
    mem = bytearray(b"\xff" * SIZE)
    for slot, (seq, image) in slots.items():
        base = slot * SECTOR
        rec = record(seq, len(image))
        mem[base:base + len(rec)] = rec
        mem[base + RECORD:base + RECORD + len(image)] = image
    with open(path, "wb") as f:
        f.write(mem)
