"""doc.py's HTML: a table cell's field names and figures are not broken
across lines, text cells are left-aligned, and the text stays escaped."""
from __future__ import annotations

from robutt_sweep.doc import cell_html, to_html


def test_cell_keeps_field_names_and_figures_whole():
    assert cell_html("clutter-13-5 clutter-13-41") == \
        '<span class="nb">clutter-13-5</span> <span class="nb">clutter-13-41</span>'
    assert cell_html("3.3 %") == "3.3&nbsp;%"
    assert cell_html("a<b & c") == "a&lt;b &amp; c"


def test_text_cells_left_figures_right():
    page = to_html("t", [("table", ["kind", "fields", "of all"], [["on its way", 51, "5.1 %"]])])
    assert '<td class="t">on its way</td><td>51</td><td>5.1&nbsp;%</td>' in page
