"""What a newcomer hit: every value out of range gets a clear error naming it, fast; every value in range works.

The modes' bound (``n_modes`` up to ``MAX_MODES``, runs at the bound in both deformations, the n that works
named for a stubbier beam), the frequency scan's bound, the beam's scales out of the floating-point range,
solution files (a file name that is no path, non-finite times, a folder that is a file), the centerline's
material coordinates, a contact stiffness that no explicit step budget can integrate, and large CSV curves.
"""
import re
import time

import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam import OutputError, ParameterError, ParameterTypeError, SolutionFileError, SolverError
from exu_floatbeam.model.body import make_body
from exu_floatbeam.model.modes import MAX_FREQUENCIES
from exu_floatbeam.scenario import MAX_MODES

STUBBY = fb.BeamParameters.nondimensional(alpha1=3.12, alpha2=1.0 / 100.0)   # l/r = 10


def test_n_modes_beyond_the_bound_is_refused_when_the_scenario_is_built_and_says_why():
    with pytest.raises(ParameterError, match=rf"n_modes must be <= {MAX_MODES} \(beyond it .* singular .*got 50"):
        fb.paper_scenario(n_modes=50, t_end=2.0)


@pytest.mark.slow
@pytest.mark.parametrize("deformation", ["quasi_static", "dynamic"])
def test_a_run_at_the_bound_works_and_tracks_the_target(deformation):
    sol = fb.simulate(fb.paper_scenario(n_modes=MAX_MODES, deformation=deformation, t_end=2.0))
    assert sol.modal.shape == (len(sol.t), 3 * MAX_MODES) and np.all(np.isfinite(sol.modal))
    # converged in n: the start transient (peak 1.6e-2) as with 4 modes, to 1e-3 of its peak (measured 6e-4 of
    # it in the dynamic run, round-off in the quasi-static one)
    coarse = fb.simulate(fb.paper_scenario(n_modes=4, deformation=deformation, t_end=2.0))
    peak = np.abs(coarse.tracking_error).max()
    assert np.abs(sol.tracking_error - coarse.tracking_error).max() < 1e-3 * peak


@pytest.mark.slow
def test_a_singular_mass_matrix_names_the_modes_above_the_cut_off_and_the_n_that_works():
    with pytest.raises(ParameterError) as err:
        make_body(STUBBY, 24)
    text = str(err.value)
    assert "n_modes = 24 is too many for this beam" in text and "cut-off frequency 1/sqrt(alpha2) = 10" in text
    works = int(text.rsplit("n_modes <= ", 1)[1].split()[0])
    assert 3 <= works < 24
    body = make_body(STUBBY, works)                       # the n it names does work
    assert np.linalg.cond(body.mass_matrix(0.0, np.zeros(body.layout.size))) < 1e13
    with pytest.raises(ParameterError, match="too many for this beam"):
        make_body(STUBBY, works + 1)


def test_frequencies_beyond_their_bound_are_refused_at_once():
    start = time.perf_counter()
    with pytest.raises(ParameterError, match=rf"n must be <= {MAX_FREQUENCIES} .*got 1000000"):
        fb.bending_frequencies(fb.paper_beam(), 10 ** 6)
    with pytest.raises(ParameterError, match=rf"n_modes must be <= {MAX_FREQUENCIES}"):
        fb.modal_basis(fb.paper_beam(), 10 ** 6)
    with pytest.raises(ParameterError, match=rf"n must be <= {MAX_FREQUENCIES}"):
        fb.axial_frequencies(fb.paper_beam(), 10 ** 9)
    assert time.perf_counter() - start < 5.0


def test_many_frequencies_are_the_increasing_roots_of_the_first_and_second_spectrum():
    omega = fb.bending_frequencies(fb.paper_beam(), 60)
    assert np.all(np.diff(omega) > 0.0)
    # beyond the cut-off the two spectra interleave: more roots per unit of omega than below it
    cut_off = 1.0 / np.sqrt(fb.paper_beam().alpha2)
    below, above = omega[omega < cut_off], omega[omega > cut_off]
    assert len(above) / (above[-1] - cut_off) > len(below) / cut_off
    # the first ones agree with the package's independent FE beam (test_modes checks them more closely)
    np.testing.assert_allclose(omega[:5], fb.fe_bending_frequencies(3.12, 1.0 / 1200.0, 5), rtol=1e-4)


@pytest.mark.parametrize("length", [1e200, 1e-200])
def test_a_beam_out_of_the_floating_point_range_is_a_parameter_error_naming_the_values(length):
    with pytest.raises(ParameterError, match=rf"alpha2 = I/\(A l\^2\) = .* out of the floating-point range with "
                                             rf"length={re.escape(repr(length))}"):
        fb.BeamParameters(length=length, youngs_modulus=1e9, density=1e3, area=1e-4, second_moment=1e-9,
                          poisson_ratio=0.3)


@pytest.fixture(scope="module")
def short_run():
    return fb.simulate(fb.paper_scenario(t_end=2.0))


@pytest.mark.parametrize("path, error, match", [
    (42, ParameterTypeError, "path must be a str or os.PathLike file name, got int 42"),
    ("", ParameterError, "path must name a file, got an empty string"),
    ("run.txt", ParameterError, "path must end in .npz"),
])
def test_save_names_a_wrong_path(short_run, path, error, match):
    with pytest.raises(error, match=match):
        short_run.save(path)


def test_save_into_a_file_says_it_is_a_file(short_run, tmp_path):
    (tmp_path / "afile").write_text("")
    with pytest.raises(OutputError, match=r"'.*afile' is a file, not a folder"):
        short_run.save(tmp_path / "afile" / "run.npz")
    with pytest.raises(OutputError, match=r"the folder '.*missing' does not exist"):
        short_run.save(tmp_path / "missing" / "run.npz")


@pytest.mark.parametrize("bad, match", [
    (lambda t: np.full_like(t, np.nan), "t hold .* non-finite values"),
    (lambda t: t[::-1].copy(), r"t do not increase \(t\[0\]"),
])
def test_load_refuses_output_times_that_are_not_finite_and_increasing(short_run, tmp_path, bad, match):
    import io
    good = tmp_path / "good.npz"
    short_run.save(good)
    with np.load(good) as data:
        arrays = {k: data[k] for k in data.files}
    arrays["t"] = bad(arrays["t"])
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    (tmp_path / "bad.npz").write_bytes(buf.getvalue())
    with pytest.raises(SolutionFileError, match=match):
        fb.Solution.load(tmp_path / "bad.npz")


def test_centerline_names_the_material_coordinate_out_of_range(short_run):
    with pytest.raises(ParameterError, match=r"X1 must hold material coordinates in \[0, 1\], got 2\.0 at index 2"):
        short_run.centerline(1.0, [0, 0.5, 2])
    with pytest.raises(ParameterError, match=r"got nan at index 0 \(and 1 more outside\)"):
        short_run.centerline(1.0, [np.nan, 0.5, -1.0])
    with pytest.raises(ParameterTypeError, match="X1 must be a 1-D array of real values"):
        short_run.centerline(1.0, ["a"])


def test_a_contact_too_stiff_for_the_step_budget_is_refused_before_the_run():
    sc = fb.paper_scenario(deformation="dynamic", t_end=0.5).replace(contact=fb.Contact(stiffness=1e12))
    start = time.perf_counter()
    with pytest.raises(SolverError, match=r"Contact\(stiffness=1e\+12\) \(at most 2\.\d+e\+08 fits\) makes the "
                                          r"motion stiff: an explicit solver needs steps below h = 1\.73e-06"):
        fb.simulate(sc)
    assert time.perf_counter() - start < 10.0           # it used to spend 41 s before its budget's error
    from exu_floatbeam.discretization import check_stiff_steps
    check_stiff_steps(sc.replace(contact=fb.Contact(stiffness=1e4)))     # a usual stiffness passes


def _curve_file(path, n):
    x = np.linspace(0.0, 10.0, n)
    rows = np.column_stack([x, 0.3 * np.sin(x)])
    np.savetxt(path, rows, delimiter=",", header="x,y", comments="", fmt="%.17g")
    return rows


def test_the_fast_csv_parser_reads_what_the_line_parser_reads(tmp_path):
    text = "# a curve\nx;y\n\n0, 0\n1;1\n# halfway\n2\t0.5\n 3 ,  0 ,\n"
    (tmp_path / "c.csv").write_text(text)
    curve = fb.SplineCurve.from_csv(tmp_path / "c.csv")
    assert curve.points == ((0.0, 0.0), (1.0, 1.0), (2.0, 0.5), (3.0, 0.0))
    (tmp_path / "bad.csv").write_text("x,y\n0,0\n1,O\n2,2\n")
    with pytest.raises(fb.CurveError, match=r"line 3 of '.*bad.csv' is not numeric: '1,O'"):
        fb.SplineCurve.from_csv(tmp_path / "bad.csv")
    (tmp_path / "nan.csv").write_text("x,y\n\n0,0\n1,nan\n")
    with pytest.raises(fb.CurveError, match=r"contains NaN or inf values \(line 4\)"):
        fb.SplineCurve.from_csv(tmp_path / "nan.csv")
    (tmp_path / "header.csv").write_text("x,y\n# nothing\n")
    with pytest.raises(fb.CurveError, match="contains no data rows"):
        fb.SplineCurve.from_csv(tmp_path / "header.csv")


@pytest.mark.slow
def test_a_million_point_csv_curve_loads_in_seconds(tmp_path):
    rows = _curve_file(tmp_path / "big.csv", 10 ** 6)
    start = time.perf_counter()
    curve = fb.SplineCurve.from_csv(tmp_path / "big.csv")
    took = time.perf_counter() - start
    assert len(curve.points) == 10 ** 6 and took < 60.0, took     # 33 s before on an idle machine, ~5 s now
    s = curve.closest(rows[[1000, 500_000]])            # the spline passes through its points
    np.testing.assert_allclose(curve.position(s), rows[[1000, 500_000]], atol=1e-9)


def test_a_sweep_out_under_a_file_is_an_output_error_naming_it(tmp_path):
    (tmp_path / "f").write_text("")
    start = time.perf_counter()
    with pytest.raises(OutputError, match=r"cannot write into '.*f': it exists and is not a folder"):
        fb.sweep(fb.paper_scenario(t_end=1.0), [{"speed": 0.03}], out=tmp_path / "f" / "s.csv", progress=False)
    assert time.perf_counter() - start < 5.0
