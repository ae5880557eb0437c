"""Griffe extension: the Sphinx conventions of the sources as Markdown.

Module constants are documented the Sphinx way, by ``#:`` comments on the
lines above them; this extension makes those comments their docstrings. A
class whose docstring is completed at import (``Model`` writes its
``Parameters`` section from its fields' metadata) gets the completed one, and
a dataclass whose fields are declared through a helper (``_field(9.7, "kg/m",
...)``) shows each field's default value in its signature. Some
docstrings cross-reference with Sphinx roles (``:func:`simulate```,
``:class:`~groundres.runtime.errors.ValidationError```) and lay out lists as
RST simple tables (columns under ``====  ====`` rules), which Markdown would
print as they are. For the API reference only (the source is not changed),
this extension rewrites each role to a code span of its target (the last
component where the target starts with ``~``, as Sphinx shows it) and each
simple table to a list, one item per row (a line whose first column is blank
continues the row above).
"""

import dataclasses
import importlib
import inspect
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


def _imported(cls):
    """The class ``cls`` describes, imported (``None`` if it cannot be)."""
    try:
        return getattr(importlib.import_module(cls.module.path), cls.name)
    except Exception:  # noqa: BLE001 - a class the build cannot import keeps its static description
        return None


def _helper_fields(cls):
    """Names of the attributes of ``cls`` declared through the ``_field`` helper."""
    return [name for name, member in cls.members.items() if str(getattr(member, "value", "")).startswith("_field(")]


class RstDocstrings(griffe.Extension):
    def on_class(self, *, cls, **kwargs):
        names = _helper_fields(cls)
        runtime = _imported(cls) if names else None
        if runtime is None:
            return
        doc = inspect.getdoc(runtime)
        if cls.docstring is not None and doc and doc != cls.docstring.value and doc.startswith(cls.docstring.value):
            cls.docstring.value = doc
        defaults = {f.name: repr(f.default) for f in dataclasses.fields(runtime) if f.name in names and f.default is not dataclasses.MISSING}
        for name, default in defaults.items():
            cls.members[name].value = default
        init = cls.members.get("__init__")  # the dataclass __init__ griffe wrote from the declarations
        for parameter in init.parameters if init is not None and init.is_function else ():
            parameter.default = defaults.get(parameter.name, parameter.default)

    def on_object(self, *, obj, **kwargs):
        if obj.docstring is None and obj.kind is griffe.Kind.ATTRIBUTE and obj.lineno:
            text = comment_docstring(obj)
            if text:
                obj.docstring = griffe.Docstring(text, lineno=obj.lineno, parent=obj)
        if obj.docstring is not None:
            obj.docstring.value = simple_tables(ROLE.sub(_code_span, obj.docstring.value))
