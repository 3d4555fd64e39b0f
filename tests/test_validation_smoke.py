"""Every validation script runs (compute(fast=True)) and returns sane numbers."""
import json
import re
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
    first, again = mod.compute(fast=True), mod.compute(fast=True)
    run = first["run"]
    assert run.solution.t[-1] == pytest.approx(40.0)
    assert np.all(np.isfinite(run.solution.tracking_error))
    files = mod.published(first)
    assert sorted(files) == ["paper/fig1_tracking_errors.png", "paper/fig2_snapshots.png", "paper/summary.json"]
    assert files == mod.published(again)            # the same computation repeated publishes the same bytes
    summary = json.loads(files["paper/summary.json"])
    assert not set(mod.RUN_DEPENDENT) & set(summary) and summary["t_end"] == 40.0
    peak = summary["peak_error_before"]["e1"]
    assert peak == float(f"{peak:.6g}") and peak == pytest.approx(run.peaks.before[0], rel=1e-5)   # rounded


def test_exudyn_crosscheck_fast(load_script):
    mod = load_script("validation", "exudyn_crosscheck")
    rows = mod.compute(fast=True)
    assert len(rows) == 5
    for name, agree, *_ in rows:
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


def test_the_command_line_writes_where_asked_and_publishes_no_fast_run(load_script, tmp_path, capsys):
    mod = load_script("validation", "modes_table")
    assert mod.main(["--fast", "--out", str(tmp_path)]) == 0
    assert "| 10 | 1 |" in (tmp_path / "modes_table.md").read_text()
    with pytest.raises(SystemExit) as stop:
        mod.main(["--fast", "--publish"])
    assert stop.value.code == 2 and "--fast runs are not published" in capsys.readouterr().err
    paper = load_script("validation", "paper_figures")
    paper.main(["--fast", "--out", str(tmp_path)])              # what `exu-floatbeam paper` writes, wall time included
    summary = json.loads((tmp_path / "paper" / "summary.json").read_text())
    assert summary["t_end"] == 40.0 and summary["wall_time_s"] > 0.0
    assert sorted(p.name for p in (tmp_path / "paper").iterdir()) == ["fig1_tracking_errors.png", "fig2_snapshots.png",
                                                                     "solution.npz", "summary.json"]


def test_the_docs_cite_every_validation_script_and_no_other():
    """validation/ holds what the docs report: every script is run by a command printed in docs/ or the README,
    and every such command names a script that exists."""
    pages = [*(VALIDATION.parent / "docs").glob("*.md"), VALIDATION.parent / "README.md"]
    text = "\n".join(p.read_text() for p in pages)
    cited = set(re.findall(r"-m validation\.(\w+)", text))
    scripts = {p.stem for p in VALIDATION.glob("*.py") if not p.name.startswith("_")}
    assert cited - scripts == set(), "commands in the docs name scripts that do not exist"
    assert scripts - cited == set(), "scripts that no page of docs/ (or the README) cites"


def test_snake_gait_optimisation_fast(load_script, tmp_path, monkeypatch):
    pytest.importorskip("cma")
    mod = load_script("validation", "snake_gait_optimisation")
    monkeypatch.setattr(mod, "FAST_GENERATIONS", 1)          # one generation of 8 runs (about 10 s)
    r = mod.compute(fast=True, runs=tmp_path)
    assert r["evaluations"] == 8 and r["replayed"] == 0 and len(r["generations"]) == 1
    assert all(0.0 <= b <= mod.B_MAX * (1 + 1e-12) for b in r["coefficients"]["optimised"])
    # PyElastica's case: 0.0277 m/s with its coefficients, 0.0268 m/s flat; the best of 8 lies in their range
    assert r["speed"]["published"] == pytest.approx(0.0277, rel=0.02)
    assert 0.02 < r["speed"]["optimised"] < 0.04
    again = mod.compute(fast=True, runs=tmp_path)             # the same seed: every evaluation replayed
    assert again["replayed"] == 8 and again["coefficients"]["optimised"] == r["coefficients"]["optimised"]
    assert "| optimised here |" in mod.markdown(r) and len(mod.figure(r)) > 1000
