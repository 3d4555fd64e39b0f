"""Every validation script runs (compute(fast=True)) and returns sane numbers."""
from pathlib import Path

import numpy as np
import pytest

VALIDATION = Path(__file__).resolve().parents[1] / "validation"


def test_every_validation_script_has_compute_and_main(load_script):
    for path in VALIDATION.glob("*.py"):
        if path.name.startswith("_"):
            continue
        module = load_script("validation", path.stem)
        assert callable(module.compute) and callable(module.main), path.name


def test_modes_table_fast(load_script):
    mod = load_script("validation", "modes_table")
    result = mod.compute(fast=True)
    assert max(r["max_rel_fe"] for r in result["rows"]) < 1e-6
    assert "| 10 | 1 |" in mod.markdown(result)


def test_paper_figures_fast(load_script):
    mod = load_script("validation", "paper_figures")
    result = mod.compute(fast=True)
    run = result["run"]
    assert run.solution.t[-1] == pytest.approx(40.0)
    assert np.all(np.isfinite(run.solution.tracking_error))
    assert set(result["adaptation"]) == {1, 2}
    assert "| 1 |" in mod.markdown(result)


def test_exudyn_crosscheck_fast(load_script):
    mod = load_script("validation", "exudyn_crosscheck")
    rows = mod.compute(fast=True)
    assert len(rows) == 5
    for name, agree, worst, *_ in rows:
        assert agree.within(**mod.BOUNDS), (name, agree)
    assert "| n=1, paper start, modal |" in mod.markdown(rows)


def test_fine_beam_comparison_fast(load_script):
    mod = load_script("validation", "fine_beam_comparison")
    r = mod.compute(fast=True)
    errors = r["table_n"][(0.0, 0.0)]
    assert all(np.isfinite(v["all"]) and v["settled"] <= v["all"] < 0.05 for v in errors.values())
    accuracy = r["accuracy"][(0.0, 0.0)]
    assert 0.0 < accuracy["step"]["all"] < min(v["all"] for v in errors.values())  # the mesh is the finer model
    f = r["frequencies"]
    # the mesh converges toward the analytic frequencies (O(h^2)): finer mesh, smaller error
    assert np.all(np.abs(f["mesh_fine"] / f["analytic"] - 1) < np.abs(f["mesh"] / f["analytic"] - 1))
    text = mod.markdown(r)
    assert "validity map" in text and "own accuracy" in text


def test_fine_beam_diagnosis_fast(load_script):
    mod = load_script("validation", "fine_beam_comparison")
    d = mod.diagnose(fast=True)
    assert all(np.isfinite(v) and 0.0 < v < 0.05 for v in d["max"].values())
    assert set(d["over_time"]) == {1.0, 2.0, 3.0}
    assert set(d["curvature"]) == {(c, start) for c in mod.CURVATURES[:2] for start in ((0.0, 0.0), mod.STARTS[0])}
    assert all(0.0 < w["settled"] <= w["all"] < 0.05 for w in d["curvature"].values())
    assert 0.0 < d["soft_angle_gains"] < 0.05
    assert set(d["swing"]) == {"mesh", 1, 2} and all(2.5 < w < 4.5 for w in d["swing"].values())
    assert set(d["plateau"]) == {2, 4} and all(0.0 < r["tail"] < 0.05 and r["tail frequency"] > 0.0
                                                for r in d["plateau"].values())
    text = mod.diagnosis_markdown(d)
    assert "that remains" in text and "100 stations" in text and "Substrate curvature" in text and "Tail swing frequency" in text


def test_swing_frequency_of_a_damped_tone_beside_another(load_script):
    mod = load_script("validation", "fine_beam_comparison")
    t = np.arange(0.0, 60.0 + 1e-9, 0.05)
    for omega in (3.29, 3.3123):
        y = 0.01 * np.exp(-0.01 * t) * np.sin(omega * t + 0.3) + 0.003 * np.sin(4.4 * t)
        assert abs(mod.swing_frequency(t, y, 5.0) - omega) < 1e-4


def test_head_load_attachment_fields_solve_the_statics(load_script):
    mod = load_script("validation", "head_load_correction")
    import exu_floatbeam as fb
    beam = fb.BeamParameters.nondimensional(alpha1=2.5, alpha2=0.004)
    x = np.linspace(0.0, 1.0, 7)
    for force, moment in ((1.0, 0.0), (0.0, 1.0), (0.7, -0.3)):
        w, psi = mod.attachment_fields(beam, force, moment)
        shear, bending = w.deriv() - psi, beam.alpha1 * beam.alpha2 * psi.deriv()
        alpha = (moment + 0.5 * force) / (1.0 / 12.0 + beam.alpha2)
        assert abs(shear(0.0)) < 1e-12 and abs(bending(0.0)) < 1e-12
        assert shear(1.0) == pytest.approx(force, abs=1e-12) and bending(1.0) == pytest.approx(moment, abs=1e-12)
        # V' = -q = a + alpha (X - 1/2) and M' + V = -m = alpha2 alpha: the rigid-body inertia of the end loads
        np.testing.assert_allclose(shear.deriv()(x), force + alpha * (x - 0.5), atol=1e-12)
        np.testing.assert_allclose(bending.deriv()(x) + shear(x), beam.alpha2 * alpha, atol=1e-12)


def test_head_load_correction_fast(load_script):
    mod = load_script("validation", "head_load_correction")
    r = mod.compute(fast=True)
    assert np.all(r["mesh_accuracy"] < 1e-3)                 # 1000 against 500 elements
    rows = {(row["basis"], row["n"]): np.array(row["errors"]) for row in r["rows"]}
    free, corrected = rows[("free-free", 4)], rows[("free-free + attachment", 4)]
    assert np.all(corrected < free / 50.0)                    # the head loads' static shapes are what is missing
    assert rows[("free-free", 4)][1] < rows[("free-free", 2)][1]   # the free-free basis converges, slowly
    assert "| free-free + attachment | 4 | 14 |" in mod.markdown(r)


def test_head_attachment_trial_basis_is_a_well_posed_ffrf_basis(load_script):
    """The trial basis spans the attachment pairs up to rigid motions and keeps the FFRF mass well conditioned."""
    mod = load_script("validation", "head_load_correction")
    import exu_floatbeam as fb
    from exu_floatbeam.model.body import make_body
    beam = fb.paper_beam()
    n = 3
    trial = mod.HeadAttachmentBasis(beam, n)
    x, wq = np.polynomial.legendre.leggauss(120)
    x, wq = 0.5 * (x + 1.0), 0.5 * wq
    modes = fb.modal_basis(beam, n)
    # the extra w and psi fields are orthonormal to the modal fields of their kind
    for extra, modal, weight in ((trial.w(x)[:, n:], modes.w(x), 1.0), (trial.psi(x)[:, n:], modes.psi(x), beam.alpha2)):
        np.testing.assert_allclose(weight * (extra * wq[:, None]).T @ modal, 0.0, atol=1e-10)
        np.testing.assert_allclose(weight * (extra * wq[:, None]).T @ extra, np.eye(2), atol=1e-10)
    # each attachment pair (w, psi) lies in span{rigid motions, w fields, psi fields}
    rigid = [np.concatenate([np.ones_like(x), 0 * x]), np.concatenate([x - 1.0, np.ones_like(x)])]
    columns = np.column_stack(rigid + [np.concatenate([c, 0 * x]) for c in trial.w(x).T]
                              + [np.concatenate([0 * x, c]) for c in trial.psi(x).T])
    for force, moment in ((1.0, 0.0), (0.0, 1.0)):
        w, psi = mod.attachment_fields(beam, force, moment)
        target = np.concatenate([w(x), psi(x)])
        residual = target - columns @ np.linalg.lstsq(columns, target, rcond=None)[0]
        assert np.linalg.norm(residual) < 1e-9 * np.linalg.norm(target)
    body = make_body(beam, trial)
    assert np.linalg.cond(body.mass_matrix(0.4, np.zeros(body.n_elastic))) < 1e3
    assert np.linalg.eigvalsh(body.stiffness).min() > 0.0


def test_head_load_trial_fast(load_script):
    mod = load_script("validation", "head_load_correction")
    rows = mod.nonlinear(fast=True)
    assert rows and all(np.isfinite(r["trial"]["all"]) and r["trial"]["all"] < 0.05 for r in rows)
    assert "| 0.1 | 0.02, 0.03 | 0 | 2 |" in mod.nonlinear_markdown(rows)


def test_exact_strains_are_the_gradient_of_their_energy_and_linearize_to_kbar(load_script):
    mod = load_script("validation", "head_load_correction")
    import exu_floatbeam as fb
    from exu_floatbeam.model.body import make_body
    beam = fb.paper_beam()
    trial = mod.HeadAttachmentBasis(beam, 3)
    body = make_body(beam, trial)
    strains = mod.ExactStrainTrial().bind(body)
    m = body.n_elastic
    q = 0.02 * np.random.default_rng(1).normal(size=m) / np.arange(1, m + 1)
    h = 1e-6
    gradient = np.array([(strains.energy(q + h * d) - strains.energy(q - h * d)) / (2 * h) for d in np.eye(len(q))])
    np.testing.assert_allclose(-strains.force(q), gradient, atol=1e-6 * np.abs(gradient).max())
    # the correction to Kbar q is of second order: a hundredth of q, a ten-thousandth of the correction
    ratio = np.abs(strains.nonlinear_part(0.01 * q)).max() / np.abs(strains.nonlinear_part(q)).max()
    assert 0.5e-4 < ratio < 2e-4


def test_contact_rigid_fast(load_script):
    mod = load_script("validation", "contact_rigid")
    r = mod.compute(fast=True)
    for engine in mod.ENGINES:
        assert r["rest"][engine]["reaction"] < 1e-9 and r["rest"][engine]["penetration"] < 1e-9
        assert r["rest"][engine]["modal"] < 1e-12
    assert all(row[e] < 1e-6 for row in r["incline"] for e in mod.ENGINES)
    assert all(row[e]["deceleration"] < 1e-6 and row[e]["distance"] < 1e-6
               for row in r["sliding"] + r["anisotropic"] for e in mod.ENGINES)
    for row in r["drop"]["rows"]:
        assert abs(row["galerkin"] - row["one_dof"]) < 1e-6 and abs(row["exudyn"] - row["one_dof"]) < 1e-6
    assert all(v["residual"] < 1e-7 for v in r["drop"]["exact"].values())     # work of damping + friction = loss
    assert "Energy balance" in mod.markdown(r)


def test_contact_winkler_fast(load_script):
    mod = load_script("validation", "contact_winkler")
    r = mod.compute(fast=True)
    errors = [row["timoshenko"] for row in r["rows"]]
    assert errors[-1] < errors[0] and r["tim_centre"] > r["eb_centre"] > 0.0
    assert "Hetenyi" in mod.markdown(r)


def test_contact_curved_fast(load_script):
    mod = load_script("validation", "contact_curved")
    r = mod.compute(fast=True)
    assert r["same_facets"]["all"] < 1e-8 and r["exact_vs_facets"]["radial"] <= r["bound"]
    assert r["rows"][0]["error"]["all"] < 0.05
    assert "sagitta" in mod.markdown(r)
