"""Adaptive refinement of a stability map: which cells to run, level by level, and which to infer.

The map's grid is speeds ``s_0 < ... < s_{m-1}`` x angles ``a_0 < ... < a_{n-1}``,
cell ``(i, j)``. A *level* of spacing ``h`` (a power of two) is the lattice

    L_h = I_h x J_h,   I_h = {i : i mod h = 0} u {m - 1}   (J_h likewise),

so that the lattices nest, ``L_h`` in ``L_{h/2}``, and ``L_1`` is the whole grid.
A new cell of a level lies between cells of the level before, on an *edge* of
a box of its lattice (one index on it) or at a box's *centre* (neither). Its
*neighbours*: an edge cell's are the two ends of its edge; a centre cell's the
four edge cells around it, new at the same level and half as far from it as
the box's corners. Neighbours *agree* when their :func:`signature` (verdict,
``left_calibrated_range``, ``negative_stiffness_reached``, ``status``) is the same.

1. The first level, spacing ``coarse``: every cell of ``L_coarse`` is run.
2. From ``h`` to ``h/2``, in two stages, the edge cells, then the centre cells:
   a cell is **run** if its neighbours disagree; otherwise it is **inferred**:
   it takes their signature and no numbers (:func:`inferred_row`). A boundary
   between two signatures therefore gets its cells run on each level, down to
   the grid's own spacing, and nothing far from a boundary is run. (Where the
   four corners of a box agree, so do its four edge cells, inferred from them,
   and its centre is inferred as well; where they disagree, the centre is run
   unless the edge cells, closer to it, agree: the cells run are a subset of
   those the corners alone would ask for.)
3. Each cell is decided from the finished cells of the stage before only (its
   neighbours), so the set of cells run depends on the grid, ``coarse`` and
   the verdicts, never on the order the cells finish in; a map resumed after
   an interruption runs exactly the cells the uninterrupted one would. The map
   (:class:`Frontier`) decides each cell as soon as its own neighbours have
   finished, not when the whole stage has: the same decisions, without the
   workers waiting at the end of each stage.

What it can miss: an island of one signature (a pocket of limit cycles, a
stable tongue) that fits between the cells of ``L_coarse`` without touching
one is inferred away, as is, at any level, a tongue narrower than that
level's spacing that crosses the line between two agreeing neighbours. A smaller ``coarse`` rules
out smaller islands (``coarse = 1`` runs every cell): a map refined again from
a finer start on the same CSV reuses every cell already run and runs only the
cells the finer start adds.
"""

import bisect
import math

from .table import key

#: The columns that must agree for a box to be inferred.
SIGNATURE = ("verdict", "left_calibrated_range", "negative_stiffness_reached", "status")


def signature(row: dict) -> tuple:
    """What two cells must share for the cells between them to be inferred: ``SIGNATURE`` of ``row``."""
    return tuple(row[name] for name in SIGNATURE)


def lattice(size: int, spacing: int) -> list[int]:
    """``{i : i mod spacing = 0} u {size - 1}``, sorted: the indices of one axis at a level."""
    return sorted(set(range(0, size, spacing)) | {size - 1})


def levels(coarse: int) -> list[int]:
    """Spacings from ``coarse`` down to 1, halving."""
    return [coarse >> k for k in range(coarse.bit_length())]


def _between(index: int, on: list[int]) -> tuple[int, ...]:
    """The lattice indices of one axis (``on``, sorted) next to ``index``: itself if it is one, else the two either side."""
    at = bisect.bisect_left(on, index)
    return (index,) if at < len(on) and on[at] == index else (on[at - 1], on[at])


class Refinement:
    """The levels of an adaptive map over ``speeds`` x ``angles`` (see the module docstring).

    Parameters
    ----------
    speeds, angles : sequence of float
        The grid's keys (as :func:`.table.key` writes them), each sorted.
    coarse : int
        Spacing of the first level, a power of two.
    """

    def __init__(self, speeds, angles, coarse):
        self.speeds, self.angles, self.coarse = list(speeds), list(angles), coarse
        self.spacings = levels(coarse)

    def cell(self, i, j):
        """The key ``(rpm, roll0_deg)`` of cell ``(i, j)``."""
        return key(self.speeds[i], self.angles[j])

    def first(self):
        """The cells of the first level (all run)."""
        h = self.coarse
        return [self.cell(i, j) for i in lattice(len(self.speeds), h) for j in lattice(len(self.angles), h)]

    def stages(self, spacing):
        """The cells new at level ``spacing // 2``, each with its neighbours: ``[edges, centres]``, each ``[(cell, neighbours, span)]``.

        The edge cells' neighbours are on level ``spacing``; the centre cells'
        are edge cells of the first stage. ``span = (rpm_low, rpm_high,
        roll0_low, roll0_high)`` of the neighbours (for a centre, its box).
        """
        m, n = len(self.speeds), len(self.angles)
        I, J = lattice(m, spacing), lattice(n, spacing)
        old_i, old_j = set(I), set(J)
        edges, centres = [], []
        for i in lattice(m, spacing // 2):
            for j in lattice(n, spacing // 2):
                if i in old_i and j in old_j:
                    continue
                around_i, around_j = _between(i, I), _between(j, J)
                span = (self.speeds[around_i[0]], self.speeds[around_i[-1]], self.angles[around_j[0]], self.angles[around_j[-1]])
                if i in old_i or j in old_j:
                    edges.append((self.cell(i, j), tuple(self.cell(p, q) for p in around_i for q in around_j), span))
                else:
                    neighbours = tuple(self.cell(p, j) for p in around_i) + tuple(self.cell(i, q) for q in around_j)
                    centres.append((self.cell(i, j), neighbours, span))
        return [edges, centres]


def decide(stage, rows):
    """The cells of ``stage`` (of :meth:`Refinement.stages`) decided from ``rows`` of their neighbours: ``(run, inferred)``.

    ``run`` is a list of cells, ``inferred`` a list of ``(cell, neighbour
    row, span)`` with ``span = (rpm_low, rpm_high, roll0_low, roll0_high)``
    of the agreeing neighbours it takes its signature from. (The map decides
    each cell as soon as its own neighbours are finished, :class:`Frontier`,
    which gives the same.)
    """
    run, inferred = [], []
    for cell, neighbours, span in stage:
        _decide(cell, neighbours, span, rows, run, inferred)
    return run, inferred


def _decide(cell, neighbours, span, rows, run, inferred):
    """Append ``cell`` to ``run`` if the rows of its ``neighbours`` disagree, else ``(cell, neighbour row, span)`` to ``inferred``."""
    found = [rows[c] for c in neighbours]
    if len({signature(row) for row in found}) == 1:
        inferred.append((cell, found[0], span))
    else:
        run.append(cell)


class Frontier:
    """An adaptive map's cells decided one by one, each as soon as its neighbours have rows (no wait for a whole level).

    A cell depends only on its neighbours of the stage before
    (:meth:`Refinement.stages`): once their rows are in, its decision is the
    one :func:`decide` makes when that whole stage has finished (the same
    rows, the same rule), so it is taken then, while other cells of the stage
    still run. The cells run and inferred are therefore those of the
    stage-by-stage rule, whatever the order the cells finish in, and the
    workers never wait for the slowest cell of a stage.

    Parameters
    ----------
    refinement : Refinement
    """

    def __init__(self, refinement):
        self._waiting = {}  # cell -> [neighbours without a row yet, neighbours, span]
        self._dependents = {}  # cell -> the cells waiting for its row
        for spacing in refinement.spacings[:-1]:
            for cell, neighbours, span in (entry for stage in refinement.stages(spacing) for entry in stage):
                self._waiting[cell] = [len(neighbours), neighbours, span]
                for neighbour in neighbours:
                    self._dependents.setdefault(neighbour, []).append(cell)

    @property
    def undecided(self):
        """How many cells are still to be decided."""
        return len(self._waiting)

    def settle(self, cell, rows):
        """``cell`` has its row in ``rows``: the cells this decides, ``(run, inferred)`` as in :func:`decide`."""
        run, inferred = [], []
        for dependent in self._dependents.pop(cell, ()):
            waiting = self._waiting[dependent]
            waiting[0] -= 1
            if waiting[0] == 0:
                del self._waiting[dependent]
                _decide(dependent, waiting[1], waiting[2], rows, run, inferred)
        return run, inferred


def inferred_row(cell: tuple[float, float], neighbour: dict, span: tuple, disturbance: str = "roll0 {} deg") -> dict:
    """The row of an inferred ``cell``: the signature of its agreeing neighbours, no numbers, ``computed`` false.

    Parameters
    ----------
    cell : tuple of float
        ``(rpm, roll0_deg)``.
    neighbour : dict
        The row of one of its neighbours (they share their signature).
    span : tuple of float
        ``(rpm_low, rpm_high, roll0_low, roll0_high)`` of the neighbours, for the message.
    disturbance : str
        How the message names the second axis, ``{}`` its span (the articulated rotor's ``"hub_x0 {} mm"``).

    Returns
    -------
    dict
        A row of ``table.COLUMNS``: ``verdict``, the flags and ``status`` of the
        neighbours; ``growth_rate_per_s`` and ``max_elastomer_deflection_mm``
        NaN (not computed); ``message`` names the neighbours; ``computed`` false.
    """
    rpm_low, rpm_high, roll_low, roll_high = span
    where = f"rpm {_span(rpm_low, rpm_high)} x " + disturbance.format(_span(roll_low, roll_high))
    return {
        "rpm": cell[0], "roll0_deg": cell[1], "verdict": neighbour["verdict"], "growth_rate_per_s": math.nan,
        "max_elastomer_deflection_mm": math.nan, "left_calibrated_range": bool(neighbour["left_calibrated_range"]),
        "negative_stiffness_reached": bool(neighbour["negative_stiffness_reached"]), "status": int(neighbour["status"]),
        "message": f"not run: inferred from the cells at {where} either side, which agree "
                   f"({neighbour['verdict']}, status {int(neighbour['status'])})",
        "computed": False,
    }


def _span(low, high):
    return f"{low:g}" if low == high else f"{low:g}-{high:g}"
