#!/usr/bin/env python3
"""Splice sections regenerated with `capsim validate --only NAME --out DIR` into
docs/validation.md (a full `capsim validate --in-place` takes ~110 min; this keeps the
report current between full runs).

usage: tools/splice_validation.py [--before CASE] docs/validation.md DIR/NAME.md [...]

Each NAME.md holds one or more "### `case`" sections and ends with its own
"## Targets and verdicts" table. A section whose heading's case name already exists
in the report replaces it (up to the next "### " or "## " heading); a new one goes
before the section "### `CASE`" given with --before, else before the "## Embedded
bodies" part. The verdict rows of the spliced files replace the rows of the same case
and quantity in the report's "## Targets and verdicts (regenerated sections)" table at
its end; the table's other rows stay.
Figures referenced by the sections must be copied to docs/validation/ separately.
"""
import re
import sys

args = sys.argv[1:]
before = None
if args[:1] == ["--before"]:
    before, args = args[1], args[2:]
report_path, parts = args[0], args[1:]
report = open(report_path, encoding="utf-8").read()
TABLE = "## Targets and verdicts (regenerated sections)"
old_rows = []
if TABLE in report:
    old_rows = [l for l in report[report.index(TABLE):].splitlines()
                if l.startswith("| ") and not l.startswith("| case ")]
    report = report[: report.index(TABLE)].rstrip() + "\n"

heading = re.compile(r"^### `([^`]+)`", re.M)
rows = []
for path in parts:
    text = open(path, encoding="utf-8").read()
    body, _, verdicts = text.partition("## Targets and verdicts")
    rows += [l for l in verdicts.splitlines() if l.startswith("| ") and not l.startswith("| case ")]
    marks = list(heading.finditer(body))
    for i, m in enumerate(marks):
        end = marks[i + 1].start() if i + 1 < len(marks) else len(body)
        section = body[m.start():end].rstrip() + "\n\n"
        name = m.group(1)
        old = re.search(r"^### `" + re.escape(name) + r"`", report, re.M)
        if old:
            nxt = re.compile(r"^#{2,3} ", re.M).search(report, old.end())
            stop = nxt.start() if nxt else len(report)
            report = report[: old.start()] + section + report[stop:]
        else:
            anchor = report.find("### `" + before + "`") if before else -1
            anchor = anchor if anchor >= 0 else report.find("## Embedded bodies")
            anchor = anchor if anchor >= 0 else len(report)
            report = report[:anchor] + section + report[anchor:]

def key(row):
    cells = [c.strip() for c in row.strip("|").split("|")]
    return tuple(cells[:2])

new_keys = {key(r) for r in rows}
rows = [r for r in old_rows if key(r) not in new_keys] + rows
if rows:
    report = report.rstrip() + "\n\n" + TABLE + "\n\n| case | quantity | measured | target | verdict |\n|---|---|---|---|---|\n"
    report += "\n".join(rows) + "\n"
open(report_path, "w", encoding="utf-8").write(report)
print(f"spliced {len(parts)} file(s), {len(rows)} verdict rows into {report_path}")
