"""doc.py - one document, two renderings: report.md and report.html.

A document is a list of blocks: ("h", level, text), ("p", text),
("table", header, rows), ("img", relative path, caption), ("link", relative
path, text).
"""
from __future__ import annotations

import html
import re

NUMBER = re.compile(r"-?[0-9.]+( %.*)?")   # a figure, right-aligned; text cells are left-aligned


def markdown(blocks: list[tuple]) -> str:
    out = []
    for b in blocks:
        if b[0] == "h":
            out.append("#" * b[1] + " " + b[2])
        elif b[0] == "p":
            out.append(b[1])
        elif b[0] == "table":
            head, rows = b[1], b[2]
            out.append("| " + " | ".join(head) + " |")
            out.append("|" + "|".join("---" if i == 0 else "---:" for i in range(len(head))) + "|")
            out += ["| " + " | ".join(str(c).replace("|", "/") for c in r) + " |" for r in rows]
        elif b[0] == "img":
            out.append(f"![{b[2]}]({b[1]})")
        elif b[0] == "link":
            out.append(f"[{b[2]}]({b[1]})")
        out.append("")
    return "\n".join(out)


def cell_html(text: str) -> str:
    """A table cell's text for the page: a word with a hyphen (a field name,
    clutter-13-869) is never broken at it, nor a number from its unit
    ("3.3 %"); the browser breaks lines only between words."""
    words = [html.escape(w) for w in str(text).split(" ")]
    words = [f'<span class="nb">{w}</span>' if "-" in w else w for w in words]
    return " ".join(words).replace(" %", "&nbsp;%")


def to_html(title: str, blocks: list[tuple]) -> str:
    e = html.escape
    out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">', f"<title>{e(title)}</title>",
           "<style>body{font-family:sans-serif;max-width:70em;margin:2em auto;padding:0 1em}"
           "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:.2em .6em}"
           "td{text-align:right}td:first-child{text-align:left}img{max-width:100%}.nb{white-space:nowrap}td.t{text-align:left}</style>",
           "</head><body>"]
    for b in blocks:
        if b[0] == "h":
            out.append(f"<h{b[1]}>{e(b[2])}</h{b[1]}>")
        elif b[0] == "p":
            out.append(f"<p>{e(b[1])}</p>")
        elif b[0] == "table":
            out.append("<table><tr>" + "".join(f"<th>{e(h)}</th>" for h in b[1]) + "</tr>")
            out += ["<tr>" + "".join(f"<td>{cell_html(c)}</td>" if NUMBER.fullmatch(str(c)) or not str(c)
                                     else f'<td class="t">{cell_html(c)}</td>' for c in r) + "</tr>" for r in b[2]]
            out.append("</table>")
        elif b[0] == "img":
            out.append(f'<figure><img src="{e(b[1])}" alt="{e(b[2])}"><figcaption>{e(b[2])}</figcaption></figure>')
        elif b[0] == "link":
            out.append(f'<p><a href="{e(b[1])}">{e(b[2])}</a></p>')
    out.append("</body></html>\n")
    return "\n".join(out)
