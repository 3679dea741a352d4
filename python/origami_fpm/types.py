"""The typed dicts that cross the boundary with the Rust core (``origami_fpm._core``).

- the summary of a run (:class:`Summary`, mirroring ``crates/origami-fpm/src/io/summary.rs``,
  the same record the CLI's ``--summary`` JSON holds) and :class:`Check`;
- the scene's tables as the core normalises them (:class:`SceneDict`);
- the raw output of ``_core.run`` (:class:`RunOutput`), of ``_core.sweep`` (:data:`SweepRow`)
  and of ``_core.mesh_curvature`` (:data:`MeshCurvature`).

Keys a record leaves out when they do not apply (``solver.instability``, ``solver.rigid``,
``contact.margin``) are in ``total=False`` classes; ``Optional`` keys are always there, ``None``
when they do not apply.
"""

from __future__ import annotations

from typing import List, Literal, Optional, TypedDict, Union, final

import numpy as np
from numpy.typing import NDArray

from .errors import UnstableError

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

BarMode = Literal["elastic", "rigid"]
#: ``solver.method``.
Method = Literal["explicit", "implicit"]
ContactMode = Literal["auto", "on", "off"]
StopReason = Literal["rest", "t_end", "interrupted", "unstable"]
CreaseKind = Literal["y", "axis", "tuck_edge", "fold", "facet"]
CurvatureClass = Literal["dome", "saddle", "cylinder", "flat"]

# -- the summary ------------------------------------------------------------------------------


class ModelSizes(TypedDict):
    """``model``: element counts."""

    bars: int
    creases: int
    panels: int
    particles: int
    tucks: int


class Instability(TypedDict):
    """``solver.instability``: what made the solver stop a run, where, and a time step (s)
    that should work."""

    step: int
    time: float
    element: str
    what: str
    suggested_dt: float


class RigidStats(TypedDict):
    """``solver.rigid``: what the rigid-bar projection cost over the run."""

    factorisations: int
    solves: int
    factor_size: int
    fallbacks: int
    split_steps: int
    substeps: int
    contact_projections: int
    contact_strained_steps: int
    contact_strain: float


class ImplicitStats(TypedDict):
    """``solver.implicit``: what the implicit method's Newton iterations cost over the run."""

    factorisations: int
    matrix_entries: int
    max_step: float
    newton_iterations: int
    projected_factorisations: int
    rejected_steps: int
    unknowns: int


class _SolverSummary(TypedDict):
    bar_stiffness_scale: float
    bars: BarMode
    damping: float
    dt: float
    dt_critical: float
    mass_scaling: float
    method: Method
    peak_bar_strain: float
    sim_time: float
    steps: int
    stop_reason: StopReason
    threads: int
    wall_time_s: float


class SolverSummary(_SolverSummary, total=False):
    """``solver``: the time step, the run's length and cost, and why it ended; ``instability``
    only for a run stopped as unstable, ``rigid`` only with rigid bars, ``implicit`` only with
    the implicit method."""

    implicit: ImplicitStats
    instability: Instability
    rigid: RigidStats


class EnergySummary(TypedDict):
    """``energy``: the terms of the last sample (J) and the balance error."""

    actuation: float
    balance_error: float
    contact: float
    damping: float
    kinetic: float
    numerical: float
    released: float
    remaining: float
    stored: float
    strain: float


class _ContactSummary(TypedDict):
    events: int
    layers: List[Literal["hinge", "vertex_panel"]]
    max_penetration: float
    mode: ContactMode
    passes: int
    unresolved_steps: int
    zone_steps: int


class ContactSummary(_ContactSummary, total=False):
    """``contact``: the layers that ran and what they did; ``margin`` (m) when contact runs."""

    margin: float


class CreaseSummary(TypedDict):
    """One crease at the end of the run (``dihedral_deg``: the paper's convention)."""

    dihedral_deg: float
    id: int
    kind: CreaseKind
    ring: Optional[int]
    tuck: Optional[int]


CurvatureSummary = TypedDict(
    "CurvatureSummary",
    {
        "class": CurvatureClass,
        "gaussian_mean": Optional[float],
        "k1": Optional[float],
        "k2": Optional[float],
        "mean_mean": Optional[float],
        "radius": float,
    },
)
CurvatureSummary.__doc__ = """``curvature``: the top surface's curvature (1/m², 1/m, m); non-finite figures are
None."""


class SymmetrySummary(TypedDict):
    """``symmetry``: largest deviation of the final crease angles from the Resch pattern's
    mirror and 120° rotation, rad."""

    mirror_rad: float
    rotation_rad: float


@final
class RestCheck(TypedDict):
    """``rest``: whether the rest state a run stopped at is a minimum of the energy."""

    #: The smallest eigenvalue of the tangent stiffness, the rigid-body modes removed, N/m.
    min_eigenvalue: float
    #: Pushes along an unstable mode before this rest (``solver.settle = "stable"``).
    perturbations: int
    stable: bool


@final
class Summary(TypedDict):
    """The summary of a finished run (for an unstable run: of its last good sample); ``rest``
    is ``None`` unless the run stopped at rest."""

    contact: ContactSummary
    creases: List[CreaseSummary]
    curvature: Optional[CurvatureSummary]
    energy: EnergySummary
    model: ModelSizes
    rest: Optional[RestCheck]
    solver: SolverSummary
    symmetry: Optional[SymmetrySummary]
    warnings: List[str]


class Check(TypedDict):
    """What ``Scene.check()`` gives: the record of ``origami-fpm check --json`` (time steps
    in s, the stored spring energy in J; a bound that nothing sets, as with rigid bars or no
    damping, is ``None``, as the JSON's ``null``), and ``warnings``, what compiling the scene
    warned of (the CLI prints those on stderr)."""

    bars: BarMode
    dt: float
    dt_critical: Optional[float]
    dt_critical_bars: Optional[float]
    dt_critical_creases: Optional[float]
    dt_critical_damping: Optional[float]
    mass_scaling: float
    model: ModelSizes
    stored_energy: float
    warnings: List[str]


class PatternCounts(TypedDict):
    """What ``_core.resch_pattern`` gives: the pattern's tucks and creases."""

    tucks: int
    creases: int


# -- the scene --------------------------------------------------------------------------------

OrAuto = Union[float, Literal["auto"]]


class PatternTable(TypedDict):
    """``[pattern]``."""

    kind: Literal["resch", "simple_fold", "fold"]
    loops: Optional[int]
    side: float
    initial_dihedral_deg: Optional[float]
    opening_deg: Optional[float]
    path: Optional[str]
    start: Optional[str]


class MaterialTable(TypedDict):
    """``[material]`` (SI)."""

    youngs_modulus: float
    thickness: float
    areal_density: float
    crease_stiffness: float


class CreasesTable(TypedDict):
    """``[creases]``: neutral angles (degrees) and stiffness overrides (N·m/m/rad)."""

    neutral_angle_deg: float
    axis_neutral_angle_deg: Optional[float]
    tuck_edge_neutral_angle_deg: Optional[float]
    axis_stiffness: Optional[float]
    tuck_edge_stiffness: Optional[float]


class SolverTable(TypedDict):
    """``[solver]``."""

    dt: OrAuto
    dt_safety: float
    allow_unstable_dt: bool
    damping: float
    mass_scaling: OrAuto
    bars: BarMode
    method: Method
    dt_max: float
    newton_tolerance: float
    newton_max_iterations: int
    settle: Literal["off", "stable"]
    bar_stiffness_scale: float
    rigid_tolerance: float
    rigid_max_iterations: int
    max_step_rotation_deg: float
    max_substeps: int
    t_end: float
    threads: int
    rest_tolerance: float
    rest_window: float
    sample_interval: float
    max_bar_strain: float
    max_energy_growth: float


class ContactTable(TypedDict):
    """``[contact]``."""

    mode: ContactMode
    hinge: Optional[bool]
    vertex_panel: Optional[bool]
    margin: Optional[float]
    max_passes: Optional[int]
    thickness: Optional[float]


class TuckSelection(TypedDict):
    """The ``select`` of a crease group: every criterion given must hold."""

    all: bool
    tucks: Optional[List[int]]
    ring: Union[None, int, List[int]]
    half_axis: Union[None, str, List[str]]
    axis: Union[None, str, List[str]]


class CreaseGroupTable(TypedDict):
    """One ``[[crease_group]]``."""

    select: TuckSelection
    neutral_angle_deg: Optional[float]
    stiffness: Optional[float]
    lock: bool
    release_at: Optional[float]
    ramp_from_deg: Optional[float]
    ramp: Optional[List[float]]


class SupportTable(TypedDict):
    """One ``[[support]]``: particles held at their start positions."""

    particles: List[int]


class OutputTable(TypedDict):
    """``[output]``: the MCAP log."""

    mcap: Optional[str]
    frame_interval: float
    color_by: Literal["kind", "tuck"]


class SceneDict(TypedDict):
    """A scene as the core normalises it: every table, every key."""

    pattern: PatternTable
    material: MaterialTable
    creases: CreasesTable
    solver: SolverTable
    contact: ContactTable
    crease_group: List[CreaseGroupTable]
    support: List[SupportTable]
    output: OutputTable


# -- raw outputs of the extension -------------------------------------------------------------


class EnergyHistory(TypedDict):
    """Named (samples,) arrays: ``time`` (s) and the energy terms (J)."""

    time: FloatArray
    stored: FloatArray
    released: FloatArray
    remaining: FloatArray
    strain: FloatArray
    kinetic: FloatArray
    damping: FloatArray
    contact: FloatArray
    actuation: FloatArray
    numerical: FloatArray


class RunOutput(TypedDict):
    """What ``_core.run`` returns (documented on :class:`origami_fpm.Result`); ``unstable`` is
    the error of a run stopped as unstable (not raised: the arrays are of its last good
    sample), else None."""

    time: FloatArray
    positions: FloatArray
    dihedral_deg: FloatArray
    energy: EnergyHistory
    crease_kind: List[CreaseKind]
    crease_tuck: IntArray
    crease_group: IntArray
    crease_ring: IntArray
    crease_locked: BoolArray
    crease_nodes: IntArray
    panel_tuck: IntArray
    panels: IntArray
    flat_positions: FloatArray
    top_vertex_particles: IntArray
    top_faces: IntArray
    summary: Summary
    report: List[str]
    unstable: Optional[UnstableError]


@final
class CaseError(TypedDict):
    """The row of a sweep case that could not run: the message and the dotted field."""

    error: str
    field: Optional[str]


SweepRow = Union[Summary, CaseError]
"""One case of ``_core.sweep``: its summary, or why it has none."""

MeshCurvature = TypedDict(
    "MeshCurvature",
    {
        "gaussian": FloatArray,
        "mean": FloatArray,
        "k1": float,
        "k2": float,
        "radius": float,
        "class": CurvatureClass,
    },
)
MeshCurvature.__doc__ = """``_core.mesh_curvature``: per-vertex Gaussian (1/m²) and mean (1/m)
curvature (NaN on the boundary), the quadric fit's k1, k2 (1/m), the radius (m) and the class."""


class SurfaceCurvature(MeshCurvature):
    """:meth:`origami_fpm.Result.curvature`: :data:`MeshCurvature` of the top surface, and its
    ``vertices`` ((vertices, 3), m)."""

    vertices: FloatArray


# -- inverse design -----------------------------------------------------------------------------

#: ``design.variables``: which tucks share an angle.
Tying = Literal["uniform", "tuck", "ring", "symmetric"]


class FitError(TypedDict):
    """A fit's error: the RMS distance of the tuck axis points to the target after the best
    rigid alignment, m, and that over the pattern radius."""

    rms_m: float
    rms_relative: float


class ShapeFit(TypedDict):
    """``fit``: the designed shape's error (as :class:`FitError`) and the top surface's
    corrugation: the RMS about their mean of the top-triangle vertices' distances to the aligned
    target, m."""

    rms_m: float
    rms_relative: float
    corrugation_m: float


class UniformFit(TypedDict):
    """``uniform``: the best uniform program (every tuck at one neutral angle, degrees), the
    design's baseline and first stage, and its fit by continuation over the pattern radius."""

    neutral_angle_deg: float
    rms_relative: float


class Verification(TypedDict):
    """``verification``: the designed scene unfolded in full from the folded state: its fit
    (m, relative), the top surface's corrugation (m), the largest Y-dihedral difference from the continuation's rest shape
    (degrees), whether that is the same equilibrium (within 0.5°), how the unfolding ended,
    whether its end is a minimum of the energy and the tangent stiffness's lowest eigenvalue
    there (N/m; ``None`` where it could not be judged), and its wall time (s)."""

    rms_m: float
    rms_relative: float
    corrugation_m: float
    max_y_diff_deg: float
    same_equilibrium: bool
    stop: StopReason
    stable: Optional[bool]
    min_eigenvalue: Optional[float]
    wall_time_s: float


Principal = TypedDict("Principal", {"k1": float, "k2": float, "class": CurvatureClass})
Principal.__doc__ = """Principal curvatures k1 ≥ k2 (1/m; a dome bulging towards +z is positive)
and the class of a surface."""


class CurvatureComparison(TypedDict):
    """``curvature``: the target's (analytic, or of its surface under the aligned axis points)
    against the achieved shape's (the verified unfolding's where there is one)."""

    target: Principal
    achieved: Principal


class Programmed(TypedDict):
    """One programmed variable: its tucks, its neutral angle (degrees) and the bound it ends
    at (within 0.05°), if any."""

    tucks: List[int]
    neutral_angle_deg: float
    at_bound: Optional[Literal["lower", "upper"]]


class RestStability(TypedDict):
    """``rest``: whether the continuation's rest shape is a minimum of the energy, and the
    tangent stiffness's lowest eigenvalue (rigid-body modes removed), N/m."""

    stable: bool
    min_eigenvalue: float


class ForwardStats(TypedDict):
    """``forward``: rest shapes solved, of them implicit unfoldings, and Newton iterations."""

    solves: int
    unfoldings: int
    newton_iterations: int


class Evaluation(TypedDict):
    """One evaluation of the optimisation (a forward solve): its stage (``"uniform"``: the
    search for the best uniform program; ``"program"``: the design's own variables), the
    programmed angles (per variable of the stage, degrees), the objective (squared relative RMS
    plus the smoothness term) and the relative RMS."""

    stage: Literal["uniform", "program"]
    angles_deg: List[float]
    objective: float
    rms_relative: float


@final
class DesignReport(TypedDict):
    """The report of a design, the record ``origami-fpm design --report`` writes
    (``crates/origami-fpm/src/design/report.rs``): the target in words, the tying and number
    of variables, the pattern radius the relative errors are of (m), the fits of the start
    program, of the best uniform program (``None`` when the variables are uniform) and of the
    design (by continuation), the verification (``None`` with
    ``verify=False``), curvatures, the designed neutral angle per tuck (degrees) and per
    variable, the rest shape's stability, L-BFGS iterations, forward-solve counts, why the
    optimiser stopped, the rounds of optimisation and verification, whether the target is
    reached (within ``tolerance``), what limits the fit in words, the wall time (s) and every
    evaluation. Non-finite numbers are ``None``, as in the JSON."""

    target: str
    variables: Tying
    variable_count: int
    pattern_radius_m: float
    start: FitError
    uniform: Optional[UniformFit]
    fit: ShapeFit
    verification: Optional[Verification]
    curvature: CurvatureComparison
    neutral_angles_deg: List[float]
    program: List[Programmed]
    rest: Optional[RestStability]
    iterations: int
    forward: ForwardStats
    stopped: str
    rounds: int
    reachable: bool
    limits: List[str]
    wall_time_s: float
    history: List[Evaluation]


ReachPoint = TypedDict(
    "ReachPoint",
    {
        "inner_deg": float,
        "outer_deg": float,
        "k1": float,
        "k2": float,
        "class": CurvatureClass,
        "stable": bool,
    },
)
ReachPoint.__doc__ = """One program of the reachability map: the neutral angles of the centre and
the outer ring (degrees; equal for a uniform program, linear by ring between), the principal
curvatures of its rest shape's axis points (1/m), their class, and whether the rest shape is a
minimum of the energy."""


class DesignOutput(TypedDict):
    """What ``_core.design`` returns (documented on :class:`origami_fpm.design.Design`): the
    report, the designed scene's tables and TOML text, the aligned axis points of the achieved
    shape and their closest target points ((tucks, 3), m, target frame), their signed
    distances ((tucks,), m), each top-mesh vertex's tuck, the top mesh's faces, and the
    verification run's raw output (``None`` unless verified)."""

    report: DesignReport
    scene: SceneDict
    scene_toml: str
    achieved_points: FloatArray
    target_points: FloatArray
    residuals: FloatArray
    vertex_tuck: IntArray
    top_faces: IntArray
    result: Optional[RunOutput]
