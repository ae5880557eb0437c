"""The stability map's CSV: its schema, its settings file, and the rules for resuming it.

Schema (``COLUMNS``), one row per cell, LF line ends::

    rpm,roll0_deg,verdict,growth_rate_per_s,max_elastomer_deflection_mm,
    left_calibrated_range,negative_stiffness_reached,status,message,computed

``verdict`` one of ``verdict.VERDICTS`` (``neutral`` since it was split from
``limit_cycle``: older maps hold ``limit_cycle`` for both); ``growth_rate_per_s`` empty when
undefined; the flags and ``computed`` ``True``/``False``; ``status`` the run's
(``constants``: 0, 1, 2, -1, -2); ``message`` the run's own message (the
solver's on a failure), on one line; ``computed`` true for a cell that was run
(an adaptive map writes false for the cells it infers from their neighbours,
``refine.inferred_row``, with the numbers empty). Numbers with 10
significant digits; a cell's key is its ``(rpm, roll0_deg)`` as written
(:func:`key`), so that what a rerun reads back matches what it asks for.

The settings of a map (``mode``, the model, the run options, the boundary's
tolerance) are kept beside the CSV in ``<out>.settings.json``. While a map
writes, it holds an exclusive lock on ``<out>.lock`` (released when the
process ends, however it ends), so two maps never write one file.

Each finished cell is appended at once, as one line in one write, and flushed;
the rows an adaptive map infers once it has finished (:mod:`.refine`) follow
in one more write.

Resuming (an ``out`` that exists), in this order:

1. ``out`` must be a regular file (a device, a folder or a pipe is refused:
   it is appended to, and may be rewritten).
2. The header must be ``COLUMNS``, or the 8 columns written before ``message``
   and ``computed`` existed (``LEGACY_COLUMNS``): such a file is rewritten
   once, atomically, with ``message`` empty and ``computed`` true (every cell
   of it was run), and resumed.
3. A last line without its newline (a map killed mid-write), and any line that
   is not a complete row, or repeats a cell, is dropped (the file is rewritten
   atomically without it, with a warning); those cells run again.
   Inferred rows (``computed`` false) are not runs: they are dropped too
   (without a warning) and the adaptive map decides them again from the cells
   run, which gives the same rows when the grid and ``coarse`` are the same.
4. Finished cells without a settings file are refused: the settings they were
   computed with are unknown. With a settings file, every setting must equal
   the new map's; otherwise the map is refused, naming each setting that
   differs. The backend is not compared (it changes no result beyond the
   integration error), nor is whether the map is adaptive and from which
   spacing (``adaptive``): the cells run are runs of the same settings either
   way, so a full map may complete an adaptive one and a finer start refine it. A settings file written before the run options were one
   type is read with that version's defaults; model fields it does not name
   take their defaults (new fields default to the old behaviour).
"""

import csv
import fcntl
import io
import json
import math
import warnings
from pathlib import Path

from ..errors import GroundresWarning, OutputError, ValidationError
from ..output import atomic_path
from ..parameters import Model
from .verdict import VERDICTS

COLUMNS = (
    "rpm",
    "roll0_deg",
    "verdict",
    "growth_rate_per_s",
    "max_elastomer_deflection_mm",
    "left_calibrated_range",
    "negative_stiffness_reached",
    "status",
    "message",
    "computed",
)
#: The columns of a map of the articulated rotor on the translating hub (``articulated_system``):
#: ``COLUMNS`` with the initial hub displacement ``hub_x0_mm`` in place of ``roll0_deg`` and the
#: largest lag angle over the run and the blades, ``max_lag_deg``, in place of the elastomer's
#: deflection; its flags ``left_calibrated_range`` and ``negative_stiffness_reached`` are ``False``
#: (it has no elastomer). A map's rows are keyed by ``COLUMNS`` in memory whatever their spelling.
ARTICULATED_COLUMNS = tuple({"roll0_deg": "hub_x0_mm", "max_elastomer_deflection_mm": "max_lag_deg"}.get(c, c) for c in COLUMNS)
#: The columns of a map of the bearingless rotor on the translating hub: ``COLUMNS`` with the initial
#: hub displacement ``hub_x0_mm`` in place of ``roll0_deg``.
HUB_COLUMNS = tuple({"roll0_deg": "hub_x0_mm"}.get(c, c) for c in COLUMNS)
#: The columns of a map written before ``message`` and ``computed`` existed.
LEGACY_COLUMNS = COLUMNS[:8]
#: Version of the settings file (absent in files written before it).
SETTINGS_FORMAT = 2
#: Run options that do not change a result and are not compared on resume.
NOT_COMPARED = ("backend",)
#: Settings of the map that do not change the result of a cell run, not compared on resume.
NOT_COMPARED_SETTINGS = ("adaptive",)


def key(rpm, roll0_deg):
    """A cell's key as written to the CSV (``%.10g``), so that a rerun matches what it reads back."""
    return (float(f"{rpm:.10g}"), float(f"{roll0_deg:.10g}"))


def one_line(text):
    """``text`` on one line (a row of the CSV is one line of the file)."""
    return " ".join(str(text).split())


def _text(value):
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.10g}"
    return str(value)


def _flag(text):
    if text not in ("True", "False"):
        raise ValueError(text)
    return text == "True"


def _parse(fields, columns):
    """A row of ``columns`` from its text fields, or ``None`` if it is not a complete row."""
    if len(fields) != len(columns):
        return None
    raw = dict(zip(columns, fields))
    try:
        row = {
            "rpm": float(raw["rpm"]), "roll0_deg": float(raw["roll0_deg"]), "verdict": raw["verdict"],
            "growth_rate_per_s": float(raw["growth_rate_per_s"]) if raw["growth_rate_per_s"] else math.nan,
            "max_elastomer_deflection_mm": float(raw["max_elastomer_deflection_mm"]) if raw["max_elastomer_deflection_mm"] else math.nan,
            "left_calibrated_range": _flag(raw["left_calibrated_range"]),
            "negative_stiffness_reached": _flag(raw["negative_stiffness_reached"]),
            "status": int(raw["status"]), "message": raw.get("message", ""),
            "computed": _flag(raw["computed"]) if "computed" in raw else True,
        }
    except ValueError:
        return None
    if row["verdict"] not in VERDICTS or not (math.isfinite(row["rpm"]) and math.isfinite(row["roll0_deg"])):
        return None
    return row


def _flat(settings, prefix=""):
    out = {}
    for name, value in settings.items():
        if isinstance(value, dict):
            out.update(_flat(value, f"{prefix}{name}."))
        else:
            out[f"{prefix}{name}"] = value
    return out


def _comparable(settings, legacy_options):
    """Settings as compared on resume: the legacy form translated, model defaults filled, ``NOT_COMPARED`` left out."""
    settings = json.loads(json.dumps(settings))
    model = dict(settings.get("model", {}))
    if "elastomer" in model:  # the describing-function variant's old name
        model.setdefault("describing", model.pop("elastomer"))
    settings["model"] = {**Model().to_dict(), **model}
    if "format" not in settings:  # written before RunOptions: its map's defaults, then what it recorded
        settings["options"] = {**legacy_options, **settings.get("options", {})}
        settings["format"] = SETTINGS_FORMAT
    settings["options"] = {k: v for k, v in settings.get("options", {}).items() if k not in NOT_COMPARED}
    return _flat({k: v for k, v in settings.items() if k not in NOT_COMPARED_SETTINGS})


def _differences(recorded, wanted):
    missing = object()
    names = sorted(set(recorded) | set(wanted))
    return [
        f"{name} is {recorded.get(name, 'not set')!r} there, {wanted.get(name, 'not set')!r} now"
        for name in names
        if recorded.get(name, missing) != wanted.get(name, missing)
    ]


class MapTable:
    """The rows of a map, in memory and (with ``path``) in its CSV; see the module docstring.

    Parameters
    ----------
    path : path-like or None
        The CSV; ``None`` keeps the rows in memory only.
    settings : dict
        The map's settings (JSON-ready), written to ``<path>.settings.json``.
    legacy_options : dict
        The run options a settings file of the old format implies.
    columns : tuple of str
        The columns as the CSV and :meth:`frame` spell them: ``COLUMNS`` or
        ``ARTICULATED_COLUMNS`` (the rows are ``COLUMNS`` dicts either way).
    """

    def __init__(self, path, settings, legacy_options, columns=COLUMNS):
        self.path = Path(path) if path is not None else None
        self.columns = tuple(columns)
        self._internal = dict(zip(self.columns, COLUMNS))
        self.rows = {}
        self._lock = None
        if self.path is None:
            return
        if self.path.exists() and not self.path.is_file():
            raise ValidationError(f"out {self.path} is not a regular file (a map's CSV is appended to and resumed from)", parameter="out")
        try:
            self._lock = open(self.path.with_name(self.path.name + ".lock"), "a")
        except OSError as err:
            raise ValidationError(f"out {self.path}: cannot write beside it ({err.strerror})", parameter="out") from err
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self.close()
            raise ValidationError(f"out {self.path} is being written by another stability map; wait for it or choose another file",
                                  parameter="out") from None
        try:
            self._open(settings, legacy_options)
        except BaseException:
            self.close()
            raise

    def _open(self, settings, legacy_options):
        meta = self.path.with_name(self.path.name + ".settings.json")
        if self.path.exists() and self.path.stat().st_size > 0:
            rows, rewrite = self._read()
            if rows and not meta.exists():
                raise ValidationError(
                    f"out {self.path} holds {len(rows)} finished cells but no settings file {meta.name}: the settings they "
                    "were computed with are unknown, so they cannot be resumed; restore that file, or remove the CSV to "
                    "start a new map",
                    parameter="out",
                )
            if rows:
                try:
                    recorded = json.loads(meta.read_text())
                except (OSError, ValueError) as err:
                    raise ValidationError(f"out {self.path}: its settings file {meta.name} cannot be read ({err})", parameter="out") from err
                differences = _differences(_comparable(recorded, legacy_options), _comparable(settings, legacy_options))
                if differences:
                    raise ValidationError(
                        f"out {self.path} holds a map made with other settings ({meta.name}): " + "; ".join(differences)
                        + "; remove both files or choose another out to start a new map",
                        parameter="out",
                    )
            self.rows = rows
            if rewrite:
                self._rewrite()
        else:
            self._rewrite()
        with atomic_path(meta) as tmp:
            Path(tmp).write_text(json.dumps(settings, indent=2, sort_keys=True) + "\n")

    def _read(self):
        """``(rows, rewrite)``: the complete rows of the CSV, and whether the file must be rewritten (module docstring)."""
        try:
            text = self.path.read_text(encoding="utf-8")
        except UnicodeDecodeError as err:
            raise ValidationError(f"out {self.path} exists and is not a stability-map CSV ({err})", parameter="out") from err
        lines = text.split("\n")
        cut = lines[-1] != ""  # the last line lost its newline: a write was cut short
        lines = lines[:-1]
        if not lines:
            return {}, True
        header = tuple(next(csv.reader([lines[0]])))
        if header not in (self.columns, LEGACY_COLUMNS if self.columns == COLUMNS else self.columns):
            raise ValidationError(
                f"out {self.path} exists with columns {','.join(header)}, not a stability map of this configuration "
                f"({','.join(self.columns)}); remove it or choose another file",
                parameter="out",
            )
        written = header
        header = tuple(self._internal.get(c, c) for c in header)
        rows, dropped, inferred = {}, int(cut), 0
        for fields in csv.reader(lines[1:]):
            row = _parse(fields, header)
            if row is None or key(row["rpm"], row["roll0_deg"]) in rows:
                dropped += 1
                continue
            if not row["computed"]:  # an inference, decided again from the runs
                inferred += 1
                continue
            rows[key(row["rpm"], row["roll0_deg"])] = row
        if dropped:
            warnings.warn(f"out {self.path}: dropped {dropped} incomplete or repeated line(s) (a map stopped mid-write); "
                          "their cells run again", GroundresWarning, stacklevel=4)
        return rows, bool(dropped or inferred) or written != self.columns

    def _rewrite(self):
        """Write the header and the rows held, atomically."""
        with atomic_path(self.path) as tmp:
            with open(tmp, "w", newline="", encoding="utf-8") as fh:
                fh.write(self._lines([self.columns] + [[row[c] for c in COLUMNS] for row in self.rows.values()]))

    @staticmethod
    def _lines(rows):
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        for row in rows:
            writer.writerow([_text(v) for v in row])
        return buffer.getvalue()

    def close(self):
        """Release the lock."""
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    def append(self, *rows):
        """Keep ``rows`` and append them to the CSV, a line each, in one write, flushed."""
        for row in rows:
            self.rows[key(row["rpm"], row["roll0_deg"])] = row
        if self.path is None or not rows:
            return
        line = self._lines([[row[c] for c in COLUMNS] for row in rows])
        try:
            with open(self.path, "a", newline="", encoding="utf-8") as fh:
                fh.write(line)
                fh.flush()
        except OSError as err:
            raise OutputError(f"cannot append to {self.path}: {err.strerror or err} (the cells before are kept)") from err

    def frame(self, keys=None):
        """The rows of ``keys`` (default: all) as a DataFrame of the map's columns, sorted by rpm, then the disturbance."""
        import pandas as pd

        rows = [self.rows[k] for k in keys] if keys is not None else list(self.rows.values())
        frame = pd.DataFrame(rows, columns=list(COLUMNS))
        frame = frame.astype({"rpm": float, "roll0_deg": float, "growth_rate_per_s": float, "max_elastomer_deflection_mm": float,
                              "left_calibrated_range": bool, "negative_stiffness_reached": bool, "status": int, "computed": bool})
        return frame.sort_values(["rpm", "roll0_deg"], ignore_index=True).rename(columns=dict(zip(COLUMNS, self.columns)))
