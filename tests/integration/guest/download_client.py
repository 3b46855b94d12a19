"""The client side of guest/download.sh, in one Python process (under TCG
each Python start costs seconds): robutt_gen.upload.upload(), the function
`robutt-gen upload` runs (cli's cmd_upload calls it with the parsed
options), for each upload, then 0x1F56 / 0x1F57 read back with the canopen
package. Only what the upload needs is imported (not the compiler's
lxml / jinja2): the guest's page cache keeps robutt-sim's and the drives'
code.

usage: download_client.py RESULTS READY GO-FIFO NAME=IMAGE[,--segmented] ...

Everything is imported and the bus opened once first, then READY is
written and the client waits for "go" on the FIFO: under TCG a Python start (modules read
over 9p) stalls the whole guest for seconds, which must happen before the
robot drives, not while it does."""
import contextlib
import io
import os
import struct
import sys
import time

import can
import can.interfaces.socketcan  # noqa: F401 (loaded by connect otherwise)
import canopen

from robutt_gen import upload as up


def readback():
    net = canopen.Network()
    net.connect(interface="socketcan", channel="vcan0", can_filters=up.answer_filter(127))
    try:
        node = canopen.RemoteNode(127, canopen.ObjectDictionary())
        net.add_node(node)
        node.sdo.RESPONSE_TIMEOUT = 5.0
        fp = struct.unpack("<I", node.sdo.upload(0x1F56, 1))[0]
        fs = struct.unpack("<I", node.sdo.upload(0x1F57, 1))[0]
        return f"0x{fp:08X} 0x{fs:08X}\n"
    except Exception as exc:  # the check reports it
        return f"readback failed: {exc}\n"
    finally:
        net.disconnect()


def main(results, ready, go, jobs):
    net = canopen.Network()
    net.connect(interface="socketcan", channel="vcan0")  # a first open, off the clock
    net.disconnect()
    with open(ready, "w") as f:
        f.write("ready\n")
    with open(go) as f:  # a FIFO: blocks, without a CPU cycle, until the script writes it
        if f.read().strip() != "go":
            return
    for job in jobs:
        name, spec = job.split("=", 1)
        image, *opts = spec.split(",")
        out, err = io.StringIO(), io.StringIO()
        t0 = time.monotonic()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = up.upload(image, "vcan0", 127, "--segmented" in opts, 5.0)
        wall = time.monotonic() - t0
        with open(f"{results}/upload-{name}.out", "w") as f:
            f.write(out.getvalue() + err.getvalue())
        with open(f"{results}/upload-{name}.rc", "w") as f:
            f.write(f"{rc}\n")
        with open(f"{results}/upload-{name}.wall", "w") as f:
            f.write(f"{wall:.3f}\n")
        time.sleep(0.3)  # ten control steps: the activation has happened
        with open(f"{results}/readback-{name}.out", "w") as f:
            f.write(readback())
    t = os.times()
    with open(f"{results}/client-cpu.txt", "w") as f:  # a figure: where the guest's CPU went
        f.write(f"user {t.user:.2f} system {t.system:.2f}\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:])
