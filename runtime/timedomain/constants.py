"""Defaults, allowed ranges and status codes of the time-domain runs.

This module imports nothing heavy (plain Python, no NumPy): the command line
reads it to state the defaults and ranges in ``--help`` without loading the
solver. The ranges are ``parameters.Range`` objects, as those of the model's
fields, so that their messages and their documentation read alike.

Allowed ranges, and why (measured on the default rotor; the tests in
``tests/reliability/test_interruption.py`` and ``tests/runtime/test_timedomain.py``
exercise their ends):

- ``RPM_RANGE``: below about 5 rpm the integrator cannot take the first
  sample interval within ``max_num_steps`` (the fuselage support makes 48
  oscillations per revolution at 5 rpm and the regularised Coulomb element
  ``fhat tanh(Delta'/epshat)``, ``fhat / epshat ~ 1/Omega``, grows stiff): the
  run ended as a solver failure at ``tau = 0``. The lower end keeps a factor 2;
  the upper end is the eigenanalysis's (``operating_point.RPM_RANGE``).
- ``RTOL_RANGE``: at ``rtol = 1e-15`` IDAS fails after one revolution (the
  error test asks for less than the rounding of the states); at ``1e-14`` it
  integrates. Above ``1e-2`` the trajectory is not resolved.
- ``ATOL_RANGE`` (nondimensional states: ``z_k`` about 1e-3, angles in rad):
  below about 1e-154 the weighted error norm overflows and IDAS never returns
  (``atol = 1e-300`` ran for minutes); from 1e-80 the first step fails. Below
  1e-20 ``atol`` no longer changes a step. Above 1e-5 the verdict's floor
  ``100 atol`` (1e-3 rad) is larger than a small initial disturbance.
- ``EPS_RANGE_M_S``: at 1e-12 m/s the Newton iteration of the first step fails
  (``tanh`` steeper than the states' rounding); 1e-10 integrates. Above 1e-3 m/s
  (4 % of the elastomer's peak rate at 1 mm and the lag frequency, about
  0.028 m/s) ``tanh(Ddot/eps)`` is no longer the Coulomb element.
- ``MAX_SAMPLES``: a run keeps every sample (``2 (N + 2)`` doubles each), so
  ``revs x points_per_rev`` is bounded (1e6 samples: 96 MB with four blades).
"""

from ..contract import KINEMATICS, LAWS, SPRING_ORDERS  # noqa: F401 (choices of RunOptions)
from ..parameters import INPUT_RANGES, Range

#: Elastomer laws (``RunOptions.elastomer``), solvers, fuselage.
ELASTOMERS = LAWS
SOLVERS = ("idas", "cvodes")
FUSELAGE = ("free", "locked")

#: Width of the Coulomb regularisation ``tanh(Ddot/eps)``, m/s: 0.2 % of the
#: elastomer's peak rate at 1 mm and the blade's lag frequency (~0.028 m/s).
#: Halving it changes no verdict and the peak responses by < 1 % (tests).
DEFAULT_EPS_M_S = 5e-5
EPS_RANGE_M_S = Range(1e-9, 1e-3, "m/s", meaning="width of the Coulomb regularisation tanh(Ddot/eps)")

#: Integration tolerances (IDAS/CVODES ``reltol``, ``abstol`` on the
#: nondimensional states: ``z_k``, angles in rad, their ``tau`` rates).
DEFAULT_RTOL = 1e-6
DEFAULT_ATOL = 1e-8
RTOL_RANGE = Range(1e-13, 1e-2, meaning="relative tolerance of IDAS/CVODES")
ATOL_RANGE = Range(1e-20, 1e-5, meaning="absolute tolerance on the nondimensional states")

#: Rotor speeds of the time domain (the upper end is every analysis's, ``INPUT_RANGES["rpm"]``).
RPM_RANGE = Range(10.0, INPUT_RANGES["rpm"].high, "rpm", meaning="rotor speed of simulate and the stability maps")

#: Revolutions of a run, samples per revolution, longest chunk (revolutions).
DEFAULT_REVS = 100.0
DEFAULT_POINTS_PER_REV = 32
POINTS_PER_REV_RANGE = Range(4, 1024, meaning="output samples per revolution")
DEFAULT_CHUNK_REVS = 32
CHUNK_REVS_RANGE = Range(1, 1024, meaning="longest integrator call between event checks (revolutions)")
#: Most samples of one run (``revs x points_per_rev``).
MAX_SAMPLES = 1_000_000

#: ``max_num_steps`` per sample interval: ordinary sample intervals take a
#: few steps, a blow-up exhausts these quickly and fails fast.
MAX_STEPS_PER_SAMPLE = 500
MAX_NUM_STEPS_RANGE = Range(1, 100_000, meaning="most solver steps per sample interval")

#: Step budget: a run stops (status ``BUDGET``) once its solver steps, failed
#: attempts included, pass ``max_steps_per_rev x revs``. Ordinary runs take
#: 30-100 steps per revolution, 1700 at 10 rpm; the budget bounds the work of
#: any run without a wall clock (a verdict must not depend on the machine).
DEFAULT_MAX_STEPS_PER_REV = 5000
MAX_STEPS_PER_REV_RANGE = Range(10, 1_000_000, meaning="step budget per revolution")
#: Window of the growth-rate fit (revolutions).
FIT_REVS_RANGE = Range(1e-3, MAX_SAMPLES, meaning="window of the growth-rate fit (revolutions)")

#: Most cells of one stability map (a 1000 x 1000 grid; about 6 hours on 2 cores).
MAX_MAP_CELLS = 1_000_000
#: Adaptive maps: default and largest spacing of the first level (grid cells, powers of two).
DEFAULT_COARSE = 8
MAX_COARSE = 1024

#: Initial fuselage angles must be below the divergence bound (degrees).
DIVERGENCE_ANGLE_DEG = 30.0
ANGLE_RANGE_DEG = Range(-DIVERGENCE_ANGLE_DEG, DIVERGENCE_ANGLE_DEG, "deg", open_low=True, open_high=True,
                        meaning="initial fuselage roll and pitch (the divergence bound)")

#: Runs judged on the hub (``hub``: the bearingless rotor on the translating
#: hub, the articulated rotor): the run stops at a hub displacement past
#: ``HUB_DIVERGENCE_MM`` in x or y; the articulated rotor's also at a lag angle
#: past ``LAG_DIVERGENCE_DEG`` (a lag stop's order; the equations are exact in
#: the angle, the rotor is not built for more). The initial hub displacement
#: is within the bound.
HUB_DIVERGENCE_MM = 500.0
LAG_DIVERGENCE_DEG = 30.0
HUB_RANGE_MM = Range(-HUB_DIVERGENCE_MM, HUB_DIVERGENCE_MM, "mm", open_low=True, open_high=True,
                     meaning="initial hub displacement (the divergence bound)")

#: Divergence bounds: the run stops at the first sample past either. An
#: elastomer deflection past this multiple of the escape deflection (where a
#: blade's static restoring force vanishes, see ``bounds.escape_deflection_m``),
#: or past ``LINEAR_DEFLECTION_BOUND_M`` when there is none (linear law); a
#: fuselage angle past ``DIVERGENCE_ANGLE_DEG``.
DIVERGENCE_FACTOR = 1.1
LINEAR_DEFLECTION_BOUND_M = 0.05

#: Gauss-Legendre points of the modal integrals (outer and nested for ``S``).
QUADRATURE_POINTS = 96

#: Status of a run (``SimulationResult.status``, the map's ``status`` column).
END, DIVERGED, DECAYED, FAILED, BUDGET = 0, 1, 2, -1, -2
STATUS_MESSAGES = {
    END: "the integration reached the end of the run",
    DIVERGED: "the response passed a divergence bound; the run stopped there",
    DECAYED: "the response decayed below the floor; the run stopped early (stable)",
    FAILED: "the solver failed",
    BUDGET: "the step budget (max_steps_per_rev x revs solver steps) ran out; the run stopped there",
}
