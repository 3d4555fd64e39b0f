"""Two candidates for the reduced body's remaining error against the exact beam, measured (standalone solver).

The best variant (``basis="krylov"``, ``elastic="exact_strain"``) is 2.51e-4 (n = 4) and 5.04e-5 (n = 8) off
the 64-element ``ObjectBeamGeometricallyExact2D`` mesh from the 0.02/0.03 start (max over t in [0, 30] of the
tail, middle and head positions; the mesh's own accuracy is 2.3e-5). This script measures what two changes of
the kinematics do to that number, on the same runs as ``validation/fine_beam_comparison.py``:

(a) **second-order rotation kinematics of the section**: the point cloud puts each station's mass on two points at
    X2 = +-r (r = sqrt(alpha2)) that move with ``S q = (u - X2 psi, w)``, linear in psi. Their exact position
    ``(u - X2 sin psi, w + X2 (cos psi - 1))`` gives the kinetic energy ``1/2 rho I (theta_dot + psi_dot)^2`` of a
    rigid section; the linear one adds ``1/2 theta_dot^2 sum m r^2 psi^2``. The exact body removes that term:
    ``I_tt`` loses ``q.P q`` and ``Q_v`` gains ``2 theta_dot (P q).q_dot`` (theta row) and ``-theta_dot^2 P q``
    (q rows), ``P = r^2 sum_j w_j psi_j psi_j^T`` (:class:`CandidateBody`).
(b) **a mean-axis (linearized Tisserand) frame instead of the head-attached one**: each field is made
    mass-orthogonal to the three rigid motions of the point cloud (``sum m S q = 0`` and ``g0.q = 0``, the
    rotation about the head). With separate u, w, psi amplitudes the fields of a basis are not each orthogonal to
    the rigid rotation (``g0 != 0``), so this is a different floating frame. The projection needs the rigid
    fields (u = 1; w = 1; w = X1 - 1 with psi = 1) appended to the families (:class:`RigidAppended`); the
    projected coordinates z map to those amplitudes by ``q = T z``, the elastic law acts as ``T^T f(T z)``. The
    linear span of frame and fields is the same; what changes is the split, which matters at second order: the
    exact strains of a field that carries a linearized rotation are not zero.

Both are checked against their identity: ``T`` = the embedding and ``P`` = 0 reproduce the package's body to
rounding (tests/unit/test_frame_candidates.py).

    .venv/bin/python -m validation.frame_candidates [--publish] [--fast]   # about 15 min on 2 cores
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

import exu_floatbeam as fb
from exu_floatbeam.galerkin import GalerkinModel, GalerkinOptions
from exu_floatbeam.model.basis import Basis, FieldLayout
from exu_floatbeam.model.body import FloatingBody, _point_cloud, axis_shape_rows, rotation
from exu_floatbeam.model.elastic import ElasticForce, ElasticLaw, ExactStrainForce, LinearElasticForce
from exu_floatbeam.model.stations import station_psi
from validation._lib.mesh_comparison import POINTS, axis_errors, reference_differences, scenario
from validation._lib.publish import table_main
from validation._lib.reference_beam import DEFAULT_STEP, simulate_reference

START = (0.02, 0.03)


class RigidAppended(Basis):
    """``inner``'s fields with the rigid fields appended: u: [.., 1], w: [.., 1, X1 - 1], psi: [.., 1].

    The appended fields contain the three rigid motions of the body (translation along e1, along e2, the
    linearized rotation about the head ``w = X1 - 1, psi = 1``), so a body on this basis alone has a singular
    FFRF mass matrix; it serves only as the space that :func:`mean_axis_transform` projects in.

    Parameters
    ----------
    inner : Basis
    """

    def __init__(self, inner: Basis):
        self.inner = inner
        self.alpha1, self.alpha2, self.n_modes = inner.alpha1, inner.alpha2, inner.n_modes
        lay = inner.layout
        self.layout = FieldLayout(lay.n_u + 1, lay.n_w + 2, lay.n_psi + 1)

    def default_station_count(self) -> int:
        """The inner basis' stations.

        Returns
        -------
        int
        """
        return self.inner.default_station_count()

    @staticmethod
    def _rigid(x, derivative: int, linear: bool) -> np.ndarray:
        """The columns 1 and (if ``linear``) X1 - 1, or their X1-derivative."""
        x = np.asarray(x, dtype=float)
        one = np.ones_like(x) if derivative == 0 else np.zeros_like(x)
        if not linear:
            return one[:, None]
        slope = {0: x - 1.0, 1: np.ones_like(x)}.get(derivative, np.zeros_like(x))
        return np.stack([one, slope], axis=1)

    def u(self, x, derivative: int = 0) -> np.ndarray:
        return np.hstack([self.inner.u(x, derivative), self._rigid(x, derivative, False)])

    def w(self, x, derivative: int = 0) -> np.ndarray:
        return np.hstack([self.inner.w(x, derivative), self._rigid(x, derivative, True)])

    def psi(self, x, derivative: int = 0) -> np.ndarray:
        return np.hstack([self.inner.psi(x, derivative), self._rigid(x, derivative, False)])

    def rigid_columns(self) -> np.ndarray:
        """The rigid motions as amplitude vectors on this basis, shape (size, 3): e1, e2, rotation about the head."""
        lay = self.layout
        r = np.zeros((lay.size, 3))
        r[lay.u.stop - 1, 0] = 1.0
        r[lay.w.stop - 2, 1] = 1.0
        r[lay.w.stop - 1, 2] = 1.0
        r[lay.psi.stop - 1, 2] = 1.0
        return r

    def embedding(self) -> np.ndarray:
        """The inner basis' amplitudes as amplitudes on this one, shape (size, inner size)."""
        inner, lay = self.inner.layout, self.layout
        e = np.zeros((lay.size, inner.size))
        for a, b in ((inner.u, lay.u), (inner.w, lay.w), (inner.psi, lay.psi)):
            rows = np.arange(b.start, b.start + (a.stop - a.start))
            e[rows, np.arange(a.start, a.stop)] = 1.0
        return e


def mean_axis_transform(appended_body: FloatingBody) -> np.ndarray:
    """``T``: the inner fields, each made mass-orthogonal to the rigid motions of the point cloud.

    ``T = E - R (R^T M R)^-1 R^T M E`` with ``E`` the embedding of the inner amplitudes, ``R`` the rigid columns
    and ``M`` the point cloud's field mass ``sum m S^T S`` on the appended basis.

    Parameters
    ----------
    appended_body : FloatingBody
        A body on a :class:`RigidAppended` basis.

    Returns
    -------
    ndarray, shape (appended size, inner size)
    """
    basis = appended_body.basis
    e, r, m = basis.embedding(), basis.rigid_columns(), appended_body.modal_mass
    return e - r @ np.linalg.solve(r.T @ m @ r, r.T @ m @ e)


@dataclasses.dataclass(frozen=True, eq=False)
class CandidateBody(FloatingBody):
    """A :class:`FloatingBody` on amplitudes ``z`` with ``q = transform z`` and an optional exact section rotation.

    ``transform`` maps the coordinates to the amplitudes of ``basis`` (the embedding: the package's body);
    ``rotary`` is ``P`` of candidate (a) in the coordinates z, or zeros (the package's linear kinematics);
    ``appended`` the body on the :class:`RigidAppended` basis that ``transform`` maps into.
    """

    transform: np.ndarray = None
    rotary: np.ndarray = None
    appended: FloatingBody = None

    def mass_matrix(self, theta: float, q: np.ndarray) -> np.ndarray:
        mat = super().mass_matrix(theta, q)
        mat[2, 2] -= q @ self.rotary @ q
        return mat

    def quadratic_velocity(self, theta: float, q: np.ndarray, theta_dot: float, q_dot: np.ndarray) -> np.ndarray:
        out = super().quadratic_velocity(theta, q, theta_dot, q_dot)
        pq = self.rotary @ q
        out[2] += 2.0 * theta_dot * (pq @ q_dot)
        out[3:] -= theta_dot * theta_dot * pq
        return out

    def accelerations(self, theta: float, q: np.ndarray, force: np.ndarray) -> np.ndarray:
        if not self.rotary.any():
            return super().accelerations(theta, q, force)
        return np.linalg.solve(self.mass_matrix(theta, q), force)

    def axis_points(self, zeta: np.ndarray, x1=None) -> np.ndarray:
        if x1 is None:
            return super().axis_points(zeta, x1)
        x1 = np.asarray(x1, dtype=float)
        shapes = axis_shape_rows(self.basis, x1) @ self.transform
        ubar = np.stack([x1 - 1.0, np.zeros_like(x1)], axis=1) + shapes @ zeta[3:]
        return zeta[:2] + ubar @ rotation(zeta[2]).T


class TransformedForce(ElasticForce):
    """``T^T f(T z)`` of an elastic force ``f`` on the amplitudes ``q = T z``.

    Parameters
    ----------
    inner : ElasticForce
    transform : ndarray, shape (size of q, size of z)
    """

    def __init__(self, inner: ElasticForce, transform: np.ndarray):
        self.inner, self.transform = inner, transform
        self.stiffness = transform.T @ inner.stiffness @ transform
        self.linear = inner.linear

    def force(self, q: np.ndarray) -> np.ndarray:
        return self.transform.T @ self.inner.force(self.transform @ q)

    def energy(self, q: np.ndarray) -> float:
        return self.inner.energy(self.transform @ q)


class TransformedLaw(ElasticLaw):
    """The elastic law of a :class:`CandidateBody`: the named law on the basis' amplitudes, seen through T."""

    name = "transformed"
    listed = False

    def __init__(self, law: str, appended_body: FloatingBody, transform: np.ndarray):
        inner = (ExactStrainForce(appended_body) if law == "exact_strain"
                 else LinearElasticForce(appended_body.stiffness))
        self.force = TransformedForce(inner, transform)

    def bind(self, body: FloatingBody) -> ElasticForce:
        return self.force


def candidate_body(beam, basis: Basis, *, frame: str = "head", exact_rotation: bool = False,
                   n_stations: int | None = None) -> CandidateBody:
    """The body of ``basis`` with a frame (``"head"``: the package's, ``"mean_axis"``) and section kinematics.

    Parameters
    ----------
    beam : BeamParameters
    basis : Basis
    frame : {"head", "mean_axis"}
    exact_rotation : bool
        Candidate (a): the section's exact rotation in the kinetic energy.
    n_stations : int, optional

    Returns
    -------
    CandidateBody
    """
    if frame not in ("head", "mean_axis"):
        raise fb.ParameterError(f"frame must be 'head' or 'mean_axis', got {frame!r}")
    appended = _point_cloud(beam, RigidAppended(basis).check(beam), n_stations or basis.default_station_count())
    t = appended.basis.embedding() if frame == "head" else mean_axis_transform(appended)
    fields = {f.name: getattr(appended, f.name) for f in dataclasses.fields(FloatingBody)}
    fields.update(layout=FieldLayout(t.shape[1], 0, 0), shapes=appended.shapes @ t,
                  axis_shapes=appended.axis_shapes @ t, head_shape=appended.head_shape @ t,
                  head_rotation=appended.head_rotation @ t, stiffness=t.T @ appended.stiffness @ t,
                  shape_sum=appended.shape_sum @ t, modal_mass=t.T @ appended.modal_mass @ t,
                  h0=t.T @ appended.h0, g0=t.T @ appended.g0, gyro=t.T @ appended.gyro @ t)
    psi_rows = station_psi(appended) @ t
    rotary = beam.alpha2 * (psi_rows.T * appended.weights) @ psi_rows if exact_rotation else np.zeros((t.shape[1],) * 2)
    body = CandidateBody(**fields, transform=t, rotary=rotary, appended=appended)
    body.__dict__["_station_psi"] = psi_rows           # station_psi's cache: the basis' psi rows seen through T
    return body


def run(n: int, basis: str, law: str, *, frame: str = "head", exact_rotation: bool = False,
        t_end: float = 30.0, refs=None) -> dict:
    """One reduced run of a candidate from the 0.02/0.03 start; its max error against each of ``refs``, its cost.

    Parameters
    ----------
    n : int
    basis : {"free_free", "attachment", "krylov"}
    law : {"linear", "exact_strain"}
    frame, exact_rotation : see :func:`candidate_body`
    t_end : float
    refs : dict of str to ReferenceResult
        The reference mesh runs; the first one's error is split into tail, middle and head.

    Returns
    -------
    dict
    """
    sc = scenario(*START, n_modes=n, t_end=t_end).replace(basis=basis)
    body = candidate_body(sc.beam, sc.basis.build(sc.beam, n), frame=frame, exact_rotation=exact_rotation,
                          n_stations=sc.n_stations)
    sc = sc.replace(elastic=TransformedLaw(law, body.appended, body.transform))
    model = GalerkinModel(sc, body=body, options=GalerkinOptions(backend="numpy"))
    t_eval = sc.output_times()
    start = time.perf_counter()
    zeta, _ = model.coordinates(model.integrate(model.initial_state(), t_eval))
    wall = time.perf_counter() - start
    points = np.array([body.axis_points(z, POINTS) for z in zeta])
    errors = {name: axis_errors(points, ref) for name, ref in refs.items()}
    first = next(iter(errors.values()))
    rot = float(np.abs(zeta[:, 3:] @ body.g0).max())            # g0 = T^T g0 of the appended basis
    return {"errors": {name: float(e.max()) for name, e in errors.items()}, "points": first.max(axis=0).tolist(),
            "wall": wall, "coordinates": body.n_coordinates, "g0_q": rot}


CASES = (  # label: (basis, law, frame, exact rotation)
    ("krylov/exact_strain, head frame (the package's)", "krylov", "exact_strain", "head", False),
    ("(a) + exact section rotation", "krylov", "exact_strain", "head", True),
    ("(b) mean-axis frame", "krylov", "exact_strain", "mean_axis", False),
    ("free_free/exact_strain, head frame", "free_free", "exact_strain", "head", False),
    ("free_free/exact_strain, (b) mean-axis frame", "free_free", "exact_strain", "mean_axis", False),
)


def compute(fast: bool = False) -> dict:
    """Every case for n = 4, 8 (fast: n = 1, t in [0, 2], 16 elements)."""
    t_end, ns, mesh = (2.0, (1,), 16) if fast else (30.0, (4, 8), 64)
    step = DEFAULT_STEP["implicit"]
    refs, ref_wall = {}, {}
    for elements, h in ((mesh, step), (2 * mesh, step / 2)):
        start = time.perf_counter()
        refs[elements, h] = simulate_reference(scenario(*START, t_end=t_end), n_elements=elements, step=h)
        ref_wall[elements, h] = time.perf_counter() - start
    rows = {(label, n): run(n, basis, law, frame=frame, exact_rotation=rot, t_end=t_end, refs=refs)
            for label, basis, law, frame, rot in CASES for n in ns}
    (coarse, fine) = refs.values()
    mesh_accuracy = float(reference_differences(coarse, fine).max())
    return {"t_end": t_end, "ns": ns, "refs": list(refs), "rows": rows, "ref_wall": ref_wall,
            "mesh_accuracy": mesh_accuracy}


def markdown(r: dict) -> str:
    """The table of :func:`compute`'s result ``r`` as markdown."""
    (m1, h1), (m2, h2) = r["refs"]
    lines = [f"# Frame and section-kinematics candidates vs the {m1}-element exact beam",
             "",
             f"Start 0.02/0.03, max over t in [0, {r['t_end']:g}] of the tail, middle and head position error "
             f"(standalone solver, numpy backend, rtol 1e-9) against the {m1}-element mesh at step {h1:g} (split "
             f"into tail, middle, head) and against the {m2}-element mesh at step {h2:g}. The two meshes differ "
             f"by {r['mesh_accuracy']:.2e} (the first one's own accuracy). `max abs g0.q`: the largest "
             "rigid-rotation content of the fields over the run (zero in the mean-axis frame).",
             "",
             f"| case | n | coordinates | error ({m1} el.) | tail | middle | head | error ({m2} el., h/2) "
             "| max abs g0.q | wall [s] |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for (label, n), row in r["rows"].items():
        tail, middle, head = row["points"]
        e1, e2 = row["errors"].values()
        lines.append(f"| {label} | {n} | {row['coordinates']} | {e1:.3e} | {tail:.2e} | {middle:.2e} "
                     f"| {head:.2e} | {e2:.3e} | {row['g0_q']:.1e} | {row['wall']:.1f} |")
    walls = ", ".join(f"{m} elements {w:.0f} s" for (m, _), w in r["ref_wall"].items())
    lines += ["", f"Reference mesh runs: {walls}."]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    """Command line: ``--fast``, ``--out DIR`` or ``--publish``; writes ``frame_candidates.md``."""
    return table_main("frame_candidates.md", compute, markdown, __doc__.split("\n\n")[0], argv)


if __name__ == "__main__":
    raise SystemExit(main())
