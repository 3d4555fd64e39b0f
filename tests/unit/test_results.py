"""Solution: save/load round trip, format version, centerline, atomic writes."""
import numpy as np
import pytest

from exu_floatbeam import FloatBeamError, ParameterError, Solution, paper_scenario, simulate
from exu_floatbeam.results import FORMAT_VERSION


@pytest.fixture(scope="module")
def short_run():
    return simulate(paper_scenario(t_end=20.0, output_step=1.0, initial_head_offset=(0.0, 0.05)))


def test_shapes(short_run):
    sol = short_run
    n = sol.scenario.n_modes
    assert sol.t.shape == (21,) and sol.head.shape == (21, 2) and sol.theta.shape == (21,)
    assert sol.tracking_error.shape == (21, 3) and sol.modal.shape == (21, 3 * n)
    assert sol.velocity.shape == (21, 3 + 3 * n)
    assert np.all(np.isnan(sol.velocity[:, 3:]))  # quasi-static: no modal state velocity


def test_save_load_round_trip(short_run, tmp_path):
    path = short_run.save(tmp_path / "run.npz")
    back = Solution.load(path)
    for name in ("t", "s", "head", "theta", "tracking_error", "modal", "velocity", "head_section"):
        np.testing.assert_array_equal(getattr(back, name), getattr(short_run, name))
    assert back.scenario.to_dict() == short_run.scenario.to_dict()
    assert back.engine == "galerkin"
    assert [p.name for p in tmp_path.iterdir()] == ["run.npz"]  # no temporary left behind


def test_load_rejects_other_versions_and_junk(short_run, tmp_path):
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    with pytest.raises(FloatBeamError, match="cannot read a Solution"):
        Solution.load(junk)
    import json
    path = short_run.save(tmp_path / "v.npz")
    with np.load(path) as data:
        arrays = dict(data)
    meta = json.loads(str(arrays["meta"]))
    meta["format_version"] = FORMAT_VERSION + 1
    arrays["meta"] = np.array(json.dumps(meta))
    np.savez(tmp_path / "future.npz", **arrays)
    with pytest.raises(FloatBeamError, match="format_version"):
        Solution.load(tmp_path / "future.npz")
    with pytest.raises(ParameterError, match="must end in .npz"):
        short_run.save(tmp_path / "x.txt")


def test_centerline_head_and_tail(short_run):
    sol = short_run
    line = sol.centerline(10.0, [0.0, 1.0])
    i = np.argmin(abs(sol.t - 10.0))
    np.testing.assert_allclose(line[1], sol.head_section[i], atol=1e-12)
    assert np.linalg.norm(line[1] - line[0]) == pytest.approx(1.0, abs=0.02)  # small deformation
    with pytest.raises(ParameterError, match="t must lie in"):
        sol.centerline(99.0)
    with pytest.raises(ParameterError, match=r"X1 must hold material coordinates in \[0, 1\], got 1\.5"):
        sol.centerline(1.0, [1.5])
