"""Griffe extension: the Sphinx conventions of the sources as Markdown.

Module constants are documented the Sphinx way, by ``#:`` comments on the
lines above them; this extension makes those comments their docstrings. Some
docstrings cross-reference with Sphinx roles (``:func:`simulate```,
``:class:`~groundres.runtime.errors.ValidationError```) and lay out lists as
RST simple tables (columns under ``====  ====`` rules), which Markdown would
print as they are. For the API reference only (the source is not changed),
this extension rewrites each role to a code span of its target (the last
component where the target starts with ``~``, as Sphinx shows it) and each
simple table to a list, one item per row (a line whose first column is blank
continues the row above).
"""

import re

import griffe

ROLE = re.compile(r":(?:py:)?(?:func|class|meth|attr|data|mod|exc|obj|const):`(~?)([^`]+)`")
RULE = re.compile(r"^ *=+( +=+)+ *$")


def _code_span(match):
    short, target = match.groups()
    return f"`{target.rsplit('.', 1)[-1] if short else target}`"


def _cells(line, starts):
    return [line[a:b].strip() for a, b in zip(starts, starts[1:] + [None])]


def simple_tables(text):
    """``text`` with every RST simple table (top and bottom rules, no header) as a list: ``- first: the rest``."""
    lines, out, i = text.split("\n"), [], 0
    while i < len(lines):
        end = next((j for j in range(i + 1, len(lines)) if RULE.match(lines[j])), None) if RULE.match(lines[i]) else None
        if end is None:
            out.append(lines[i])
            i += 1
            continue
        starts = [m.start() for m in re.finditer(r"=+", lines[i])]
        rows = []
        for line in lines[i + 1:end]:
            cells = _cells(line, starts)
            if rows and not cells[0]:
                rows[-1] = [f"{a} {b}".strip() for a, b in zip(rows[-1], cells)]
            elif any(cells):
                rows.append(cells)
        out += [f"- {row[0]}: {' '.join(row[1:])}" for row in rows]
        i = end + 1
    return "\n".join(out)


def comment_docstring(obj) -> str:
    """The ``#:`` comment lines just above ``obj``'s first line, without their marks ("" if none)."""
    lines = obj.lines_collection[obj.filepath]
    comment = []
    for line in reversed(lines[: obj.lineno - 1]):
        if not line.strip().startswith("#:"):
            break
        comment.insert(0, line.strip()[2:].strip())
    return "\n".join(comment)


class RstDocstrings(griffe.Extension):
    def on_object(self, *, obj, **kwargs):
        if obj.docstring is None and obj.kind is griffe.Kind.ATTRIBUTE and obj.lineno:
            text = comment_docstring(obj)
            if text:
                obj.docstring = griffe.Docstring(text, lineno=obj.lineno, parent=obj)
        if obj.docstring is not None:
            obj.docstring.value = simple_tables(ROLE.sub(_code_span, obj.docstring.value))
