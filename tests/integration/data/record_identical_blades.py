"""Record the reference of ``test_dissimilar_blades.py``: the time domain of identical blades before per-blade parameters.

Run it in a checkout of commit a212634 (one omega1, Psi1, J for all blades):
``python tests/integration/data/record_identical_blades.py OUT.npz``. It stores the
packed operating points by name, the generated mass and forcing at a few states,
two trajectories at tight tolerances and a small stability map.
"""

import sys

import numpy as np

from groundres.runtime import contract, generated, timedomain as td
from groundres.runtime.parameters import time_domain_model

MODEL = time_domain_model()
TIGHT = {"rtol": 1e-10, "atol": 1e-12}
CASES = {"nonlinear_nonlinear_450": ("nonlinear", "nonlinear", 450.0), "linear_linear_550": ("linear", "linear", 550.0)}

out = {}
rng = np.random.default_rng(11)
points = [(rng.uniform(0, 2 * np.pi), rng.normal(scale=0.01, size=6), rng.normal(scale=0.01, size=6)) for _ in range(5)]
out["points_tau"] = np.array([t for t, _, _ in points])
out["points_q"] = np.array([q for _, q, _ in points])
out["points_qd"] = np.array([qd for _, _, qd in points])
for name, (law, kinematics, rpm) in CASES.items():
    system = td.time_domain_system(MODEL, rpm, elastomer=law, kinematics=kinematics)
    for key, value in system.values.items():
        out[f"{name}_value_{key}"] = value
    out[f"{name}_J"] = system.J
    mass = generated.load(contract.time_function(law, kinematics, "mass"), "casadi")
    forcing = generated.load(contract.time_function(law, kinematics, "forcing"), "casadi")
    out[f"{name}_mass"] = np.array([mass(t, q, system.p).full() for t, q, _ in points])
    out[f"{name}_forcing"] = np.array([forcing(t, q, qd, system.p).full().ravel() for t, q, qd in points])
out["linear_linear_550_cvodes"] = td.simulate(MODEL, 550.0, 1.0, revs=3, elastomer="linear", kinematics="linear",
                                              solver="cvodes", **TIGHT).state
out["nonlinear_nonlinear_450_idas"] = td.simulate(MODEL, 450.0, 2.0, revs=3, **TIGHT).state
frame = td.stability_map(MODEL, [400.0, 500.0, 600.0], [0.5, 2.0, 8.0], progress=False, revs=40)
out["map_verdict"] = frame["verdict"].to_numpy().astype(str)
out["map_growth_rate_per_s"] = frame["growth_rate_per_s"].to_numpy()
np.savez_compressed(sys.argv[1], **out)
