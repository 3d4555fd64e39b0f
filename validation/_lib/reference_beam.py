"""Independent reference: a fine geometrically exact beam mesh in Exudyn under the physical feedback.

The robot body is discretized with ``ObjectBeamGeometricallyExact2D`` elements
(shear-deformable, Simo–Reissner; 3-node quadratic elements by default, nodes
``NodeRigidBody2D`` with coordinates ``(x, y, phi)``, ``phi`` the cross-section
angle) with the nondimensional section of the paper's eq. (6): mass per length
1, rotary inertia per length ``alpha2``, axial stiffness ``alpha1``, shear
stiffness 1, bending stiffness ``alpha1 alpha2``, length 1. ``X1 = 0`` is the
tail node, ``X1 = 1`` the head node.

It is loaded by the physical variants of the feedback (DESIGN E4–E7; the
Galerkin engine's ``head_feedback="section"``, ``shape_feedback="nodal"``):

* (10a) at the head node, ``F = kd (eta(s) - x_h) + kbd (s_dot eta'(s) - v_h)``
  (gap ``g = 0``), a global force on the head node's position;
* (10b) on the head node's rotation coordinate,
  ``T = kt (theta_eta(s) - phi_h) + kbt (s_dot theta_eta'(s) - phi_h_dot)``;
* (10c, nodal) at every node ``i``, ``F_i = kb l_i (eta(s_bar(x_i)) - x_i)``
  toward the closest substrate point of the node's current position, with
  ``l_i`` the node's share of the length (:func:`nodal_weights`).

All loads are one ``ObjectGenericODE2`` on all mesh nodes with zero mass: its
``forceUserFunction`` evaluates them in one vectorized call per residual (one
closest-point projection of all nodes), and the linear part of the head PD law
sits in its (diagonal) stiffness and damping matrices, so that the Newton
matrix contains it exactly: ``kbt`` acting on the head node's small rotary
inertia is the stiffest term of the system (a real pole near -3e6 at 64
elements), which rules out explicit integrators.

Time integration: generalized-alpha with ``SPECTRAL_RADIUS`` and the fixed step
``DEFAULT_STEP``; see there for the refinement study behind both.

Shared by the validation scripts (``validation/``), not part of the package: it
imports Exudyn, writes no file and never starts the renderer.
"""

from __future__ import annotations

import math
import tempfile
import time
from dataclasses import dataclass

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (
    NodeRigidBody2D,
    ObjectBeamGeometricallyExact2D,
    ObjectGenericODE2,
    SensorNode,
    VObjectBeamGeometricallyExact2D,
    VObjectGenericODE2,
)
from scipy.sparse import csr_matrix

from exu_floatbeam._validate import integer as check_int
from exu_floatbeam._validate import positive as check_positive
from exu_floatbeam.errors import ParameterError, SolverError
from exu_floatbeam.model.control import head_force, head_ramp, head_torque, spring_forces, target_state
from exu_floatbeam.parameters import BeamParameters
from exu_floatbeam.scenario import Scenario

SOLVERS = ("implicit", "explicit")
SPRING_RULES = ("shape", "trapezoid")
DEFAULT_STEP = {"implicit": 1.25e-3}
"""Default time step per solver (nondimensional).

Implicit: from the refinement study (paper scenario with the physical feedback,
t_end = 30, 64 quadratic elements, offsets 0 and (0, 0.02) / 0.03 rad): one
run takes about 30 s on 2 cores. For t >= 5 the head/middle/tail positions
change by at most 3.3e-6 against a step 4x smaller and by at most 3e-6 against
256 elements; the head angle by at most 6e-8. During the start transient
(t < 5) the positions differ by up to ~3e-5 at any step and mesh tried (down to
h = 3e-4, up to 256 elements): the step loads at t = 0 excite undamped
vibrations of the mesh up to its highest frequencies (~900 at 64 elements),
whose phase no practical step resolves.

Explicit (RK4): no default; ``kbt`` on the head section's rotary inertia
(~ alpha2 h_e / 10) is a real pole near -3e6 at 64 elements, stable only for
steps below ~1e-6."""
SPECTRAL_RADIUS = 1.0
"""Generalized-alpha spectral radius at infinity (1: no numerical dissipation).

The head section is almost massless and follows a first-order law
(``kbt phi_dot ~ -kt phi + ...``); for such a stiff-damped coordinate
generalized-alpha with rho < 1 is still second order but with a large error
constant: the head angle changed by 1.2e-4 on halving h = 2.5e-3 with rho = 0.9,
by 1.3e-7 with rho = 1. Positions are insensitive to rho, and no ringing of the
undamped stiff poles was seen."""

NEWTON_RELATIVE_TOLERANCE = 1e-8
NEWTON_ABSOLUTE_TOLERANCE = 1e-10
"""Exudyn's defaults; 1e-10 / 1e-12 are not reachable in round-off and stop the fixed-step solver."""


@dataclass(frozen=True)
class ReferenceItems:
    """Exudyn item indices added by :func:`build_reference`.

    Attributes
    ----------
    nodes : tuple of int
        ``NodeRigidBody2D`` mesh nodes ordered from the tail (X1 = 0) to the head (X1 = 1).
    elements : tuple of int
        ``ObjectBeamGeometricallyExact2D`` elements, tail to head.
    feedback : int
        The ``ObjectGenericODE2`` carrying the head PD loads (10a, 10b) and the nodal springs (10c).
    material_coordinates : tuple of float
        X1 of every node (nondimensional), shape (n_nodes,).
    weights : tuple of float
        Spring weights ``l_i`` of the nodes (see :func:`nodal_weights`, sum 1), shape (n_nodes,).
    tail_node, middle_node, head_node : int
        The nodes at X1 = 0, 0.5, 1 (entries of ``nodes``).
    tail_sensor, middle_sensor, head_sensor : int
        ``SensorNode`` of ``CoordinatesTotal`` (x, y, phi) at those nodes, stored internally.
    """

    nodes: tuple[int, ...]
    elements: tuple[int, ...]
    feedback: int
    material_coordinates: tuple[float, ...]
    weights: tuple[float, ...]
    tail_node: int
    middle_node: int
    head_node: int
    tail_sensor: int
    middle_sensor: int
    head_sensor: int


@dataclass(frozen=True)
class ReferenceResult:
    """Output of :func:`simulate_reference` (nondimensional, global coordinates).

    Attributes
    ----------
    t : ndarray, shape (N,)
        Output times ``0, output_step, ..., t_end``.
    tail, middle, head : ndarray, shape (N, 2)
        Positions of the axis material points X1 = 0, 0.5 and 1.
    head_angle : ndarray, shape (N,)
        Head cross-section angle (the head node's rotation coordinate, continuous) [rad].
    n_elements, nodes_per_element : int
        Mesh of the run.
    step : float
        Time step used.
    solver : str
        ``"implicit"`` or ``"explicit"``.
    wall_time : float
        Seconds spent in ``SolveDynamic``.
    """

    t: np.ndarray
    tail: np.ndarray
    middle: np.ndarray
    head: np.ndarray
    head_angle: np.ndarray
    n_elements: int
    nodes_per_element: int
    step: float
    solver: str
    wall_time: float


# ----------------------------------------------------------------------------- mesh
def _check_mesh(n_elements, nodes_per_element):
    n_elements = check_int("n_elements", n_elements, 1)
    if nodes_per_element not in (2, 3):
        raise ParameterError(f"nodes_per_element must be 2 or 3, got {nodes_per_element!r}")
    if nodes_per_element == 2 and n_elements % 2:
        raise ParameterError(f"with 2-node elements n_elements must be even (X1 = 0.5 must be a node), "
                             f"got {n_elements}")
    return n_elements, int(nodes_per_element)


def add_mesh(mbs, beam: BeamParameters, n_elements: int, nodes_per_element: int, head, angle: float):
    """Straight, stress-free mesh from the tail to ``head`` along ``(cos angle, sin angle)``.

    Reference coordinates are the initial configuration (initial displacements
    and velocities zero); every node's reference rotation is ``angle``.
    Returns (node indices, element indices, X1 of the nodes).
    """
    order = nodes_per_element - 1
    x1 = np.linspace(0.0, 1.0, order * n_elements + 1)
    e1 = np.array([math.cos(angle), math.sin(angle)])
    points = np.asarray(head, dtype=float) + np.outer(x1 - 1.0, e1)
    nodes = [mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[float(p[0]), float(p[1]), float(angle)]))
             for p in points]
    a1, a2 = beam.alpha1, beam.alpha2
    elements = []
    for e in range(n_elements):
        elements.append(mbs.AddObject(ObjectBeamGeometricallyExact2D(
            nodeNumbers=nodes[order * e:order * e + nodes_per_element],   # [start, (mid,) end]
            length=1.0 / n_elements, massPerLength=1.0, crossSectionInertia=a2,
            bendingStiffness=a1 * a2, axialStiffness=a1, shearStiffness=1.0,
            visualization=VObjectBeamGeometricallyExact2D(show=False))))
    return nodes, elements, x1


def nodal_weights(n_elements: int, nodes_per_element: int, rule: str = "shape") -> np.ndarray:
    """Length shares ``l_i`` of the mesh nodes for the nodal springs, shape (n_nodes,), sum 1.

    ``rule="shape"``: ``l_i`` is the integral of node i's shape function, i.e.
    the consistent lumping of a distributed load: the trapezoid rule for 2-node
    elements (h/2 at the ends, h inside), Simpson's rule (h/6, 2h/3, h/6 per
    element) for 3-node elements. ``rule="trapezoid"``: the trapezoid rule over
    the node grid for either element (second order only).
    """
    n_elements, nodes_per_element = _check_mesh(n_elements, nodes_per_element)
    if rule not in SPRING_RULES:
        raise ParameterError(f"spring_weights must be one of {', '.join(map(repr, SPRING_RULES))}, got {rule!r}")
    order = nodes_per_element - 1
    n_nodes = order * n_elements + 1
    if rule == "trapezoid" or order == 1:
        h = 1.0 / (n_nodes - 1)
        w = np.full(n_nodes, h)
        w[[0, -1]] = 0.5 * h
        return w
    w = np.zeros(n_nodes)
    for e in range(n_elements):
        w[2 * e:2 * e + 3] += np.array([1.0, 4.0, 1.0]) / (6.0 * n_elements)
    return w


def _diagonal(values: np.ndarray):
    """Sparse (triplet) MatrixContainer with ``values`` on the diagonal; zeros are left out."""
    index = np.flatnonzero(values)
    container = exu.MatrixContainer()
    container.SetWithSparseMatrix(csr_matrix((values[index], (index, index)), shape=(len(values), len(values))))
    return container


def _feedback_functions(scenario: Scenario, reference: np.ndarray, weights: np.ndarray,
                        stiffness: np.ndarray, damping: np.ndarray):
    """``forceUserFunction`` and ``jacobianUserFunction`` of the feedback object.

    The object's equation is ``K q + D q_t = f_user`` with diagonal ``K``, ``D``
    (``stiffness``, ``damping``: their diagonals, shape (3 n_nodes,)), so
    ``f_user`` returns the physical generalized loads plus ``K q + D q_t``: the
    net load is the physical one, and Exudyn's Newton matrix gets ``K``, ``D``
    (the exact head PD part and an isotropic spring stiffness ``kb l_i``). The
    Jacobian user function returns zero (no numerical differentiation of the
    Python call), except during a ramped start (``scenario.head_ramp``), where
    the head PD acts at the fraction r(t) of the ``K``, ``D`` entries: it then
    returns ``-(1 - r) (K_h fODE2 + D_h fODE2_t)`` on the head node's rows, so
    that Newton's matrix is the true one (with the full ``D_h`` of the stiff
    head rate terms and r near 0 the modified Newton iteration stalls).
    """
    gains, substrate, speed = scenario.gains, scenario.substrate, scenario.speed
    n_nodes = len(weights)
    zero = _diagonal(np.zeros(3 * n_nodes))
    head_stiffness = np.zeros(3 * n_nodes)
    head_damping = np.zeros(3 * n_nodes)
    head_stiffness[-3:] = (gains.position_gain, gains.position_gain, gains.angle_gain)
    head_damping[-3:] = (gains.velocity_gain, gains.velocity_gain, gains.angular_velocity_gain)

    def force(mbs, t, item_index, q, q_t):
        q = np.asarray(q)
        q_t = np.asarray(q_t)
        state = (reference + q).reshape(n_nodes, 3)           # total (x, y, phi) per node
        rate = q_t.reshape(n_nodes, 3)
        load = np.zeros((n_nodes, 3))
        if gains.shape_gain != 0.0:
            load[:, :2] = spring_forces(gains, substrate, state[:, :2], weights)     # (10c), nodal
        target = target_state(substrate, speed, t)
        ramp = head_ramp(t, scenario.head_ramp)                                     # 1 unless a ramped start
        load[-1, :2] += ramp * head_force(gains, target, state[-1, :2], rate[-1, :2])     # (10a), g = 0
        load[-1, 2] += ramp * head_torque(gains, target, state[-1, 2], rate[-1, 2])       # (10b)
        return load.reshape(-1) + stiffness * q + damping * q_t

    def jacobian(mbs, t, item_index, q, q_t, f_ode2, f_ode2_t):
        ramp = head_ramp(t, scenario.head_ramp)
        if ramp == 1.0:
            return zero
        return _diagonal(-(1.0 - ramp) * (f_ode2 * head_stiffness + f_ode2_t * head_damping))

    return force, jacobian


def build_reference(mbs, scenario: Scenario, *, n_elements: int = 64, nodes_per_element: int = 3,
                    spring_weights: str = "shape") -> ReferenceItems:
    """Add the beam mesh, its feedback loads and three sensors to ``mbs``.

    The start is the Galerkin engine's: straight and at rest, head at
    ``eta(0) + along * tangent + normal * left normal``, angle
    ``theta_eta(0) + initial_angle_offset``, the body behind the head.
    Nothing is assembled or solved.

    Parameters
    ----------
    mbs : exudyn MainSystem
    scenario : Scenario
        Uses beam (alpha1, alpha2), substrate, gains, speed and the initial
        offsets; needs ``head_feedback="section"``, ``shape_feedback="nodal"``
        and ``gap=(0, 0)``. ``mode``, ``n``, ``n_stations``, ``integrator``,
        ``rtol`` and ``atol`` do not apply to the mesh.
    n_elements : int
        Number of beam elements (>= 1; even for 2-node elements so that X1 = 0.5 is a node).
    nodes_per_element : {3, 2}
        Quadratic (default; frequencies converge like h^4) or linear (h^2) elements.
    spring_weights : {"shape", "trapezoid"}
        Length shares ``l_i`` of the nodal springs, see :func:`nodal_weights`.

    Returns
    -------
    ReferenceItems
    """
    if not isinstance(scenario, Scenario):
        raise ParameterError(f"scenario must be a Scenario, got {type(scenario).__name__}")
    if (scenario.head_feedback, scenario.shape_feedback) != ("section", "nodal"):
        raise ParameterError(
            "the reference mesh implements only the physical feedback, head_feedback='section' with "
            f"shape_feedback='nodal'; got head_feedback={scenario.head_feedback!r}, "
            f"shape_feedback={scenario.shape_feedback!r}")
    if scenario.gap != (0.0, 0.0):
        raise ParameterError(f"the reference mesh supports gap=(0, 0) only, got gap={scenario.gap!r}")
    n_elements, nodes_per_element = _check_mesh(n_elements, nodes_per_element)

    sub = scenario.substrate
    tangent = sub.tangent(0.0)
    normal = np.array([-tangent[1], tangent[0]])
    along, off = scenario.initial_head_offset
    head = sub.position(0.0) + along * tangent + off * normal
    angle = float(sub.angle(0.0)) + scenario.initial_angle_offset
    nodes, elements, x1 = add_mesh(mbs, scenario.beam, n_elements, nodes_per_element, head, angle)

    n_nodes = len(nodes)
    weights = nodal_weights(n_elements, nodes_per_element, spring_weights)
    reference = np.column_stack([head[0] + (x1 - 1.0) * math.cos(angle),
                                 head[1] + (x1 - 1.0) * math.sin(angle),
                                 np.full(n_nodes, angle)]).reshape(-1)
    # diagonals of the feedback object's K and D (x, y, phi per node)
    g = scenario.gains
    n_coordinates = 3 * n_nodes
    stiffness = np.zeros((n_nodes, 3))
    damping = np.zeros((n_nodes, 3))
    stiffness[:, :2] = (g.shape_gain * weights)[:, None]
    stiffness[-1] += (g.position_gain, g.position_gain, g.angle_gain)
    damping[-1] = (g.velocity_gain, g.velocity_gain, g.angular_velocity_gain)
    stiffness, damping = stiffness.reshape(-1), damping.reshape(-1)
    force, jacobian = _feedback_functions(scenario, reference, weights, stiffness, damping)
    feedback = mbs.AddObject(ObjectGenericODE2(
        nodeNumbers=nodes, massMatrix=_diagonal(np.zeros(n_coordinates)),
        stiffnessMatrix=_diagonal(stiffness), dampingMatrix=_diagonal(damping),
        forceUserFunction=force, jacobianUserFunction=jacobian, visualization=VObjectGenericODE2(show=False)))

    middle = (n_nodes - 1) // 2
    sensors = [mbs.AddSensor(SensorNode(nodeNumber=nodes[k], outputVariableType=exu.OutputVariableType.CoordinatesTotal,
                                        writeToFile=False, storeInternal=True))
               for k in (0, middle, n_nodes - 1)]
    return ReferenceItems(nodes=tuple(nodes), elements=tuple(elements), feedback=feedback,
                          material_coordinates=tuple(float(v) for v in x1),
                          weights=tuple(float(v) for v in weights),
                          tail_node=nodes[0], middle_node=nodes[middle], head_node=nodes[-1],
                          tail_sensor=sensors[0], middle_sensor=sensors[1], head_sensor=sensors[2])


# ------------------------------------------------------------------------- simulate
def _step_grid(scenario: Scenario, step: float):
    """Step that divides output_step, and the number of steps to t_end."""
    n_outputs = round(scenario.t_end / scenario.output_step)
    per_output = max(1, math.ceil(scenario.output_step / step - 1e-9))
    step = scenario.output_step / per_output
    n_steps = n_outputs * per_output
    if abs(n_outputs * scenario.output_step - scenario.t_end) > 1e-9 * scenario.t_end:
        raise ParameterError(f"t_end must be a multiple of output_step for the reference, got "
                             f"t_end={scenario.t_end!r}, output_step={scenario.output_step!r}")
    return step, n_steps


def simulation_settings(scenario: Scenario, step: float, n_steps: int, solver: str,
                        spectral_radius: float = SPECTRAL_RADIUS):
    """Exudyn settings of :func:`simulate_reference`: fixed step, nothing written to files."""
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.restart.write = False
    ss.solution.sensors.writePeriod = scenario.output_step
    ss.show.computationTime = False
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ti = ss.timeIntegration
    ti.startTime = 0.0
    ti.endTime = scenario.t_end
    ti.numberOfSteps = n_steps
    ti.verboseMode = 0
    ti.verboseModeFile = 0
    ti.adaptiveStep = False            # the stated step is the step (refinement studies)
    ti.automaticStepSize = False
    if solver == "implicit":
        ti.generalizedAlpha.spectralRadius = spectral_radius
        ti.generalizedAlpha.computeInitialAccelerations = True
        ti.newton.relativeTolerance = NEWTON_RELATIVE_TOLERANCE
        ti.newton.absoluteTolerance = NEWTON_ABSOLUTE_TOLERANCE
        # a fresh Jacobian per step (2 Newton iterations per step instead of 3-5 with the one of t = 0)
        ti.newton.modifiedNewtonJacUpdatePerStep = True
    else:
        ti.explicitIntegration.computeEndOfStepAccelerations = False
    return ss


def simulate_reference(scenario: Scenario, *, n_elements: int = 64, step: float | None = None,
                       solver: str = "implicit", nodes_per_element: int = 3,
                       spectral_radius: float = SPECTRAL_RADIUS, spring_weights: str = "shape") -> ReferenceResult:
    """Integrate the reference mesh of ``scenario`` over ``t`` in [0, t_end].

    Makes its own SystemContainer; Exudyn's output directory points to a
    temporary folder during the run and nothing is written.

    Parameters
    ----------
    scenario : Scenario
        See :func:`build_reference`; ``t_end`` must be a multiple of ``output_step``.
    n_elements, nodes_per_element : int
        Mesh (see :func:`build_reference`).
    spring_weights : {"shape", "trapezoid"}
        See :func:`nodal_weights`.
    step : float, optional
        Time step; reduced if needed so that it divides ``output_step``.
        Default ``DEFAULT_STEP["implicit"]``; required for ``"explicit"``.
    solver : {"implicit", "explicit"}
        Generalized-alpha (second order), or classical RK4 with a fixed step
        (stable only for steps below ~1e-6, see ``DEFAULT_STEP``).
    spectral_radius : float
        Generalized-alpha spectral radius at infinity, 0 <= rho <= 1 (default ``SPECTRAL_RADIUS``).

    Returns
    -------
    ReferenceResult
    """
    if not isinstance(scenario, Scenario):
        raise ParameterError(f"scenario must be a Scenario, got {type(scenario).__name__}")
    if solver not in SOLVERS:
        raise ParameterError(f"solver must be one of {', '.join(map(repr, SOLVERS))}, got {solver!r}")
    if step is None:
        if solver not in DEFAULT_STEP:
            raise ParameterError(f"solver={solver!r} needs an explicit step (stable only below ~1e-6)")
        step = DEFAULT_STEP[solver]
    step, n_steps = _step_grid(scenario, check_positive("step", step))
    if not 0.0 <= spectral_radius <= 1.0:
        raise ParameterError(f"spectral_radius must lie in [0, 1], got {spectral_radius!r}")

    saved_directory = exu.config.outputDirectory
    with tempfile.TemporaryDirectory(prefix="exu_floatbeam_reference_") as scratch:
        exu.config.outputDirectory = scratch
        try:
            sc = exu.SystemContainer()
            mbs = sc.AddSystem()
            items = build_reference(mbs, scenario, n_elements=n_elements, nodes_per_element=nodes_per_element,
                                    spring_weights=spring_weights)
            mbs.Assemble()
            settings = simulation_settings(scenario, step, n_steps, solver, spectral_radius)
            kind = exu.DynamicSolverType.GeneralizedAlpha if solver == "implicit" else exu.DynamicSolverType.RK44
            start = time.perf_counter()
            try:
                ok = mbs.SolveDynamic(settings, solverType=kind)
            except Exception as err:  # Exudyn raises its own error types (and user-function errors)
                raise SolverError(f"Exudyn {solver} solver failed at t = {_current_time(mbs):.6g} "
                                  f"(of {scenario.t_end:.6g}): {err}") from err
            wall = time.perf_counter() - start
            if not ok:
                raise SolverError(f"Exudyn {solver} solver did not finish: stopped at t = {_current_time(mbs):.6g} "
                                  f"(of {scenario.t_end:.6g})")
            data = [np.asarray(mbs.GetSensorStoredData(s)) for s in
                    (items.tail_sensor, items.middle_sensor, items.head_sensor)]
        finally:
            exu.config.outputDirectory = saved_directory

    t = data[2][:, 0]
    expected = np.arange(round(scenario.t_end / scenario.output_step) + 1) * scenario.output_step
    if t.shape != expected.shape or not np.allclose(t, expected, rtol=0.0, atol=1e-6 * scenario.output_step):
        raise SolverError(f"sensor output times do not match the grid 0:{scenario.output_step}:{scenario.t_end} "
                          f"({t.size} values, expected {expected.size})")
    for d in data:
        if not np.all(np.isfinite(d)):
            bad = d[np.argmax(~np.all(np.isfinite(d), axis=1)), 0]
            raise SolverError(f"the reference state became non-finite at t = {bad:.6g} (of {scenario.t_end:.6g})")
    return ReferenceResult(t=expected, tail=data[0][:, 1:3], middle=data[1][:, 1:3], head=data[2][:, 1:3],
                           head_angle=data[2][:, 3], n_elements=n_elements, nodes_per_element=nodes_per_element,
                           step=step, solver=solver, wall_time=wall)


def _current_time(mbs) -> float:
    try:
        return float(mbs.systemData.GetTime())
    except Exception:  # the state may be unavailable after a failed solve
        return math.nan


# ------------------------------------------------------------------------ frequencies
def reference_frequencies(beam: BeamParameters, n_elements: int = 64, n: int = 5, *,
                          nodes_per_element: int = 3) -> np.ndarray:
    """First ``n`` elastic free-free bending frequencies of the unconstrained mesh, units 1/t_bar.

    From ``mbs.ComputeODE2Eigenvalues`` (omega^2) of the straight mesh along
    the x axis: the three smallest eigenvalues (the rigid modes) are dropped,
    and of the rest a mode is bending if its eigenvector carries more kinetic
    energy (lumped with the nodal weights) in the transverse displacement
    and the section rotation than in the axial displacement.

    Parameters
    ----------
    beam : BeamParameters
        Uses alpha1 and alpha2.
    n_elements, nodes_per_element : int
        Mesh (see :func:`build_reference`).
    n : int
        Number of frequencies (>= 1).

    Returns
    -------
    ndarray, shape (n,)
    """
    if not isinstance(beam, BeamParameters):
        raise ParameterError(f"beam must be a BeamParameters, got {type(beam).__name__}")
    n = check_int("n", n, 1)
    n_elements, nodes_per_element = _check_mesh(n_elements, nodes_per_element)
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    nodes, _, _ = add_mesh(mbs, beam, n_elements, nodes_per_element, head=(1.0, 0.0), angle=0.0)
    mbs.Assemble()
    values, vectors = mbs.ComputeODE2Eigenvalues()
    values, vectors = np.asarray(values), np.asarray(vectors)
    order = np.argsort(values)
    values, vectors = values[order], vectors[:, order]
    omega = np.sqrt(np.abs(values))
    if not omega[2] < 1e-4 * omega[3]:
        raise SolverError(f"expected three rigid modes, got the frequencies {omega[:4]}")
    w = nodal_weights(n_elements, nodes_per_element)
    axial = (w[:, None] * vectors[0::3] ** 2).sum(axis=0)
    bending = (w[:, None] * (vectors[1::3] ** 2 + beam.alpha2 * vectors[2::3] ** 2)).sum(axis=0)
    found = omega[3:][(bending > axial)[3:]]
    if found.size < n:
        raise ParameterError(f"the mesh with {n_elements} elements has only {found.size} bending modes, "
                             f"asked for n={n}")
    return found[:n].copy()
