"""Nonlinear time-domain response of the rotor/fuselage (spec section 4), and the stability map.

One run (:func:`simulate`) goes through these stages, one module each:

==================  ===================================================================
``options``         :class:`RunOptions` (how to run) and :class:`InitialCondition`
                    (where to start): frozen, validated once
``system``          the operating point: blade mode, modal integrals, packed ``p``
                    (:func:`time_domain_system`, :class:`TimeDomainSystem`)
``forms``           the DAE (IDAS) and ODE (CVODES, NumPy: :func:`explicit_rhs`)
                    forms of the generated equations, and the integrator builder
``solver``          :class:`~.solver.Solver`: chunks, terminal events, retries,
                    step budget
``bounds``          the terminal events (divergence bounds, decay) and the law's
                    range (:func:`escape_deflection_m`, :func:`negative_stiffness_onset_m`)
``capture``         the solver's printed output, and Ctrl-C the solver swallows
``verdict``         stable, unstable, limit cycle or solver failure (:func:`judge`)
``result``          :class:`SimulationResult` with its checks (:func:`jacobi_integral`)
                    and the multiblade transform (:func:`multiblade`)
``simulation``      :func:`simulate`, the door
``maps``            :func:`stability_map` and :func:`stability_boundary`
``refine``          the adaptive map's levels: which cells to run, which to infer
``table``           the map's CSV: schema, settings file, resuming
``executors``       where a map's cells run: this process, a process pool, Dask
``constants``       defaults, allowed ranges, status codes (imports nothing heavy)
``hub``             runs judged on the hub: initial hub displacement, response, decay
==================  ===================================================================

The bearingless rotor on the translating hub (a ``BearinglessHubModel``)
runs through the same stages, from the hub displaced and judged on the hub's
motion (``hub``). The articulated rotor (an ``ArticulatedModel``, on either
support) has its own operating point, bounds, verdict on the hub and result
in ``articulated_system``; :func:`simulate` and :func:`stability_map`
dispatch to it, and it runs through the same ``solver`` and ``forms``.

The names below are imported from their modules on first use, so that
``import groundres.runtime.timedomain.options`` (the command line's ``--help``)
does not load the solver.
"""

import importlib

_EXPORTS = {
    "RunOptions": "options",
    "InitialCondition": "options",
    "TimeDomainSystem": "system",
    "time_domain_system": "system",
    "modal_integrals": "system",
    "mode_integrals": "system",
    "explicit_rhs": "forms",
    "initial_accelerations": "forms",
    "escape_deflection_m": "bounds",
    "negative_stiffness_onset_m": "bounds",
    "Verdict": "verdict",
    "judge": "verdict",
    "VERDICTS": "verdict",
    "SimulationResult": "result",
    "jacobi_integral": "result",
    "multiblade": "result",
    "simulate": "simulation",
    "HubInitialCondition": "hub",
    "ArticulatedResult": "articulated_system",
    "stability_map": "maps",
    "stability_boundary": "maps",
    "COLUMNS": "table",
    "BOUNDARY_COLUMNS": "maps",
    "HUB_BOUNDARY_COLUMNS": "maps",
}

__all__ = sorted([*_EXPORTS, "constants"])


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value
        return value
    if name == "constants":
        return importlib.import_module(".constants", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return __all__
