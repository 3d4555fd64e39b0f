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
    errors = r["table"][(0.0, 0.0)]
    runs = [v for row in errors.values() for v in row.values()]
    assert all(np.isfinite(v["all"]) and v["settled"] <= v["all"] < 0.05 and v["cost"] > 0 for v in runs)
    accuracy = r["accuracy"][(0.0, 0.0)]
    assert 0.0 < accuracy["step"]["all"] < min(v["all"] for v in runs)  # the mesh is the finer model
    assert errors[mod.BEST][2]["all"] < errors[mod.PAPER][2]["all"]     # the enriched basis is the better one
    assert len(mod.figure(r).axes) == 3
    f = r["frequencies"]
    # the mesh converges toward the analytic frequencies (O(h^2)): finer mesh, smaller error
    assert np.all(np.abs(f["mesh_fine"] / f["analytic"] - 1) < np.abs(f["mesh"] / f["analytic"] - 1))
    ex = r["exudyn"]
    assert all(0.0 < v["all"] < 0.05 and v["cost"] > 0 for v in ex.values())
    assert ex[mod.BEST, mod.EXUDYN_STEPS[-1]]["all"] < ex[mod.PAPER, mod.EXUDYN_STEPS[-1]]["all"]
    text = mod.markdown(r)
    assert "Validity map" in text and "own accuracy" in text and "Exudyn engine" in text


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


def test_head_load_correction_fast(load_script):
    mod = load_script("validation", "head_load_correction")
    r = mod.compute(fast=True)
    assert np.all(r["mesh_accuracy"] < 1e-3)                 # 1000 against 500 elements
    rows = {(row["basis"], row["n"]): np.array(row["errors"]) for row in r["rows"]}
    free, corrected = rows[("free-free", 4)], rows[("free-free + attachment", 4)]
    assert np.all(corrected < free / 50.0)                    # the head loads' static shapes are what is missing
    assert rows[("free-free", 4)][1] < rows[("free-free", 2)][1]   # the free-free basis converges, slowly
    assert "| free-free + attachment | 4 | 14 |" in mod.markdown(r)
    package = rows[('basis="attachment" (its w and psi fields)', 4)]
    assert np.all(package < free / 10.0)   # the package's basis (its pairs made rigid-free) fixes it as well


def test_validity_map_fast(load_script, tmp_path):
    mod = load_script("validation", "validity_map")
    r = mod.compute(fast=True, out=tmp_path / "map.csv", workers=1)
    res = r["result"]
    assert len(res) == 4 and res.counts()["ok"] == 4
    offsets, ns, paper = mod._grid(res, "paper")
    _, _, best = mod._grid(res, "best")
    assert list(ns) == [2] and len(offsets) == 2
    assert np.all((0.0 < best) & (best < paper) & (paper < 0.05))   # the enriched basis is the closer one
    assert "| 2 |" in mod.markdown(r) and len(mod.figure(r).axes) >= 2
    assert (tmp_path / "map.csv").exists()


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


def test_shape_adaptation_fast(load_script, tmp_path):
    mod = load_script("validation", "shape_adaptation")
    r = mod.compute(fast=True)
    rows = r["rows"]
    assert {k[0] for k in rows} == set(mod.substrates())
    paper, best = rows[("paper", mod.PAPER, 1)][20.0], rows[("paper", mod.BEST, 1)][20.0]
    assert best.rms_gap < 0.1 * paper.rms_gap and best.curvature_ratio > paper.curvature_ratio
    agree = r["dynamic"][mod.BEST]["agreement"]
    assert agree.head < 1e-6 and agree.theta < 1e-6
    text = mod.markdown(r)
    assert f"| {mod.BEST} | 1 | 20 |" in text and "**spline**" in text
    assert len(mod.figure(r).axes) == 6
    docs = tmp_path / "validation.md"
    docs.write_text(f"before\n{mod.DOCS_BEGIN}\nold\n{mod.DOCS_END}\nafter\n")
    mod.update_docs("new\n", docs)
    assert docs.read_text() == f"before\n{mod.DOCS_BEGIN}\nnew\n{mod.DOCS_END}\nafter\n"


def test_frame_candidates_fast(load_script):
    mod = load_script("validation", "frame_candidates")
    r = mod.compute(fast=True)
    rows = r["rows"]
    assert len(rows) == len(mod.CASES)
    for (label, _), row in rows.items():
        assert all(0.0 < e < 0.05 for e in row["errors"].values()), label
    package = rows[mod.CASES[0][0], 1]
    mean_axis = rows[mod.CASES[2][0], 1]
    assert package["g0_q"] > 1e-8 > 1e-14 > mean_axis["g0_q"]     # the frames differ; the projection holds
    assert "| (b) mean-axis frame | 1 |" in mod.markdown(r)


def test_pd_lag_fast(load_script):
    mod = load_script("validation", "pd_lag")
    r = mod.compute(fast=True)
    rows = r["rows"]
    alone = rows["PD alone (mean_axis)"]["peaks"][0]
    fed = rows["acceleration feedforward k = 1 (conforming_scenario)"]["peaks"][0]
    assert fed[0] < 1e-2 * alone[0] and np.all(fed < alone)
    foot = rows["d* = foot of eta(s) on the chord"]["peaks"][0]
    assert foot[0] == pytest.approx(alone[0], rel=0.02)          # another chord point leaves the lag
    assert "| centrifugal part only |" in mod.markdown(r)


def test_segments_trial_fast(load_script):
    mod = load_script("validation", "segments_trial")
    r = mod.compute(fast=True, progress=lambda line: None)
    rows = r["rows"]
    assert rows and not any("failed" in row for row in rows)
    assert all(np.isfinite(row["error"]) and 0.0 < row["error"] < 0.05 and row["wall"] > 0 for row in rows)
    assert all(max(row["joint_gap"]) < 1e-10 for row in rows if row["k"] > 1)
    by = {(row["k"], row["n"], row["basis"], row["elastic"]): row for row in rows}
    assert by[1, 1, "krylov", "exact_strain"]["error"] < by[1, 1, "free_free", "exact_strain"]["error"]
    assert by[2, 2, "free_free", "linear"]["coordinates"] == 18 and by[2, 2, "free_free", "linear"]["dof"] == 15
    text = mod.markdown(r)
    assert "## What the numbers show" in text and "| 2 | 2 | free_free/linear | 18 (15) |" in text
