"""MkDocs hook: replace ``<!-- input-ranges -->`` by the allowed range of every physical input.

The tables are written from the ranges the code checks (``Model`` and ``ArticulatedModel`` field
metadata, ``parameters.INPUT_RANGES``) when the
documentation is built, so they cannot drift from the code.
"""

from dataclasses import fields

from groundres.runtime.parameters import INPUT_RANGES, ArticulatedModel, Model, allowed_values
from groundres.runtime.timedomain.constants import ANGLE_RANGE_DEG, MAX_MAP_CELLS, MAX_SAMPLES, RPM_RANGE
from groundres.runtime.timedomain.options import RunOptions

MARKER = "<!-- input-ranges -->"


def _cell(text):
    return str(text).replace("|", "\\|")


def tables():
    """The Markdown tables: ``Model`` fields, ``ArticulatedModel`` fields, then the other inputs."""
    lines = ["**Model fields** (Python `Model(...)`, the keys of a `--config` TOML file; the model options of the "
             "commands, `--xi1`, `--amplitude`, `--zeta-roll`, `--modes`, ..., set the field of the same name):", "",
             "| field | meaning | allowed | default (spec) |", "|---|---|---|---|"]
    for f in fields(Model):
        text = f"`{_cell(allowed_values(f.name))}`"
        default = f"{f.default:g}" if isinstance(f.default, float) else f.default
        lines.append(f"| `{f.name}` | {_cell(f.metadata['help'])} | {text} | `{default}` |")
    lines += ["", "**ArticulatedModel fields** (a model file with `rotor = \"articulated\"`, `support = \"hub_xy\"`, "
              "such as `--config hammond1974`; every physical field is required):", "",
              "| field | meaning | allowed |", "|---|---|---|"]
    for f in fields(ArticulatedModel):
        lines.append(f"| `{f.name}` | {_cell(f.metadata['help'])} | `{_cell(allowed_values(f.name, ArticulatedModel))}` |")
    lines += ["", "**Other inputs** of the analysis functions (Python parameter; the command-line flag has the same "
              "name with `-` for `_`):", "", "| parameter | meaning | allowed |", "|---|---|---|"]
    for name, allowed in INPUT_RANGES.items():
        lines.append(f"| `{name}` | {_cell(allowed.meaning)} | `{_cell(allowed.describe(name))}` |")
    lines += ["", "**Time domain** (`simulate`, the stability maps; Python `RunOptions` fields and the initial "
              f"condition; a run has at most {MAX_SAMPLES:,} samples, a map at most {MAX_MAP_CELLS:,} cells):", "",
              "| parameter | meaning | allowed |", "|---|---|---|",
              f"| `rpm` | {_cell(RPM_RANGE.meaning)} | `{_cell(RPM_RANGE.describe('rpm'))}` |"]
    for name in ("roll0_deg", "pitch0_deg"):
        lines.append(f"| `{name}` | initial fuselage angle | `{_cell(ANGLE_RANGE_DEG.describe(name))}` |")
    for f in fields(RunOptions):
        allowed = f.metadata.get("range")
        if allowed is not None:
            lines.append(f"| `{f.name}` | {_cell(allowed.meaning)} | `{_cell(allowed.describe(f.name))}` |")
    return "\n".join(lines) + "\n"


def on_page_markdown(markdown, page, config, files):
    if MARKER not in markdown:
        return markdown
    return markdown.replace(MARKER, tables())
