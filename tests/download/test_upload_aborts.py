"""robutt-gen upload explains every abort code the controller's download
path can send: the codes listed in rb_kb_download.h's comment and its
RB_KB_AB_* defines are all in robutt_gen.upload.ABORTS (a code added to
the firmware without its explanation fails here)."""
import re
from pathlib import Path

from robutt_gen import upload

ROOT = Path(__file__).resolve().parents[2]
HEADER = ROOT / "firmware" / "include" / "rb_kb_download.h"


def firmware_codes():
    text = HEADER.read_text()
    block = text[text.index("Abort codes of a download that fails"):text.index("Activation:")]
    listed = {int(c, 16) for c in re.findall(r"\b0x0[68]0[0-9A-F]{5}\b", block)}
    defined = {int(c, 16) for c in re.findall(r"#define RB_KB_AB_\w+ (0x[0-9A-Fa-f]{8})u", text)}
    return listed, defined


def test_the_header_lists_what_it_defines():
    listed, defined = firmware_codes()
    assert defined and defined <= listed, f"RB_KB_AB_* not in the comment: {sorted(map(hex, defined - listed))}"


def test_every_code_of_the_download_path_is_explained():
    listed, defined = firmware_codes()
    assert len(listed) >= 7
    missing = sorted(hex(c) for c in listed | defined if c not in upload.ABORTS)
    assert not missing, f"robutt-gen upload cannot explain {missing}"
    assert "maxima" in upload._abort_text(0x06040047)
