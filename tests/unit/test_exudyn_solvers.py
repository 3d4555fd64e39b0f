"""The Exudyn engine's solvers and its C++-side feedback as a user's script sees them: the implicit solver for the
stiff variant, a collapsed implicit step stopping at once, the integration split at breakpoints, the hold's
post-step refresh chained to the user's and failing loudly when unhooked, the section head in C++."""
import exudyn as exu
import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.analysis import agreement
from exu_floatbeam.exudyn_model import ExudynOptions, add_float_beam, add_path_following, integrate
from exu_floatbeam.exudyn_model import simulate as exudyn_simulate
from exu_floatbeam.exudyn_model.options import DEFAULT_TOLERANCE
from exu_floatbeam.exudyn_model.run import _solution, build_system
from exu_floatbeam.exudyn_model.shape_hold import HoldSchedule
from exu_floatbeam.exudyn_model.solver import _stop_times, integrate_trusted
from exu_floatbeam.model.control import target_state
from exu_floatbeam.model.head import FrameHead, SectionHead

OFFSET = dict(initial_head_offset=(0.0, 0.2), initial_angle_offset=0.3)


def test_the_solver_follows_the_head_feedback_unless_chosen():
    options = ExudynOptions()
    assert options.solver_for(SectionHead()) == "GeneralizedAlpha" and options.solver_for(FrameHead()) == "DOPRI5"
    assert ExudynOptions(solver="DOPRI5").solver_for(SectionHead()) == "DOPRI5"
    # substrate contact: the implicit solver, where the contact is held with the other loads
    assert options.solver_for(FrameHead(), contact=True) == "GeneralizedAlpha"
    assert ExudynOptions(solver="DOPRI5").solver_for(FrameHead(), contact=True) == "DOPRI5"
    # the mean-axis target: compiled into the held step, per stage in Python on DOPRI5
    assert options.solver_for(FrameHead(), mean_axis=True) == "GeneralizedAlpha"
    # no tolerances in the scenario: the engine's own defaults (a fixed implicit step, its explicit tolerance)
    default = fb.paper_scenario(deformation="dynamic", t_end=1.0, head_feedback="section", **OFFSET)
    assert default.rtol is None and default.atol is None
    assert ExudynOptions().explicit_tolerance(default) == DEFAULT_TOLERANCE
    assert ExudynOptions().implicit_accuracy(default) is None
    sc = default.replace(rtol=1e-8, atol=1e-10)
    # the scenario's tolerances in this engine's terms: the explicit solvers' absolute one, the implicit accuracy
    assert ExudynOptions().explicit_tolerance(sc) == min(sc.rtol, sc.atol)
    assert ExudynOptions(tolerance=1e-9).explicit_tolerance(sc) == 1e-9
    assert ExudynOptions().implicit_accuracy(sc) == pytest.approx(1e4 * sc.rtol)
    assert ExudynOptions(implicit_step=0.01).implicit_accuracy(sc) is None
    sol = exudyn_simulate(sc, implicit_step=0.01)
    assert sol.info.method == "GeneralizedAlpha" and sol.info.details["implicit_step"] == 0.01
    assert sol.info.details["accuracy_estimate"] is None and sol.info.details["loads"] == "held"
    assert np.all(np.isfinite(sol.modal)) and sol.t[-1] == 1.0
    for kwargs, match in [(dict(implicit_step=0.0), "implicit_step must be finite and > 0, got 0.0"),
                          (dict(hold_tolerance=-1.0), "hold_tolerance must be finite and > 0, got -1.0"),
                          (dict(solver="Radau"), "solver must be one of 'auto', 'DOPRI5', 'ODE23', "
                                                 "'GeneralizedAlpha', got 'Radau'")]:
        with pytest.raises(fb.ParameterError, match=match):
            ExudynOptions(**kwargs)


def test_a_collapsed_implicit_step_stops_at_once_with_the_time():
    """Where Newton cannot converge (a discontinuous restoring force) the step halves down to its minimum: stop."""
    beam = fb.paper_beam()
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    items = add_float_beam(mbs, beam, fb.modal_basis(beam, 1))

    def chatter(t, q, q_t, out):
        out[6] -= 1e6 * np.sign(q[6] - 1e-4)

    items.forces.add("chatter", chatter)
    mbs.Assemble()
    with pytest.raises(fb.SolverError, match=r"GeneralizedAlpha reached its minimum step size 1e-05 at t = "
                                             r"[0-9.e-]+ \(of 1\) and was stopped: Newton did not converge"):
        integrate(mbs, items, np.linspace(0.0, 1.0, 3), solver="GeneralizedAlpha", implicit_step=0.01)


@pytest.mark.slow
def test_the_last_step_shortened_by_the_times_round_off_is_no_collapse():
    """After ~10^4 fixed steps the solver's time lags the output time by ~1e-10 and it ends the interval with a
    step that short: the paper run at its length (t = 500) was stopped at t = 238 as if Newton had failed."""
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1, head_feedback="section", t_end=240.0)
    sol = exudyn_simulate(sc)
    assert sol.info.method == "GeneralizedAlpha" and sol.t[-1] == 240.0 and np.all(np.isfinite(sol.modal))
    reference = fb.simulate(sc.replace(t_end=240.0))
    assert agreement(reference, sol).within(head=1e-4, theta=1e-4, modal=1.0)


def test_the_integration_is_split_at_breakpoints_and_sampled_on_the_grid():
    np.testing.assert_array_equal(_stop_times(np.array([0.0, 0.5, 1.0]), (0.25, 1.0, 2.0, -1.0, 0.5)),
                                  [0.25, 0.5, 1.0])
    # a target crossing the kink inside an output interval: split there, outputs still on the grid
    path = fb.PaperPath(s_end=3.0, kink=0.3, coefficient=0.4)
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1, t_end=12.0, output_step=1.5, substrate=path,
                           speed=0.04)
    assert sc.breakpoint_times() == pytest.approx((7.5,))
    split = exudyn_simulate(sc, closest_points="stage", tolerance=1e-11)
    np.testing.assert_allclose(split.t, sc.output_times())
    reference = fb.simulate(sc.replace(rtol=1e-11, atol=1e-12), "galerkin")
    assert agreement(reference, split).within(head=1e-8, theta=1e-8, modal=1e-5)


KINK_PATH = fb.PaperPath(s_end=3.0, kink=0.3, coefficient=0.4)      # the target passes the kink at t = 7.5


def test_the_head_loads_take_each_side_of_a_kink_in_their_own_interval():
    """At the breakpoint time the ``SolveSteps`` call ending there sees the arch's rate, the one starting there the
    line's; the symbolic torque and the Python law alike; away from a jump the time is left alone."""
    beam = fb.paper_beam()
    gains = fb.ControlGains()
    arch = gains.angular_velocity_gain * 0.04 * 2.0 * KINK_PATH.coefficient    # kbt speed dtheta/ds on the arch
    for head, how in [("frame", "symbolic"), ("section", "symbolic"), ("frame", "python")]:
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        items = add_float_beam(mbs, beam, fb.modal_basis(beam, 1), position=(0.0, 0.0), angle=0.0)
        following = add_path_following(mbs, items, KINK_PATH, gains, 0.04, head_feedback=head, head_loads=how)
        piece = following.target_piece
        assert following.head_loads == how and piece in following.watchers
        mbs.Assemble()
        if how == "symbolic":   # the torque's target part at zero displacement and velocity (the angle is 0 there)
            torque = following.symbolic_functions[1]
            arguments = (0, 0.0, 0.0, 0.0, 0.0, 0.0) if head == "frame" else (0.0,)

            def target(t, torque=torque, mbs=mbs, arguments=arguments):
                return abs(torque.Evaluate(mbs, t, *arguments))
        else:                   # the commanded rate the Python law evaluates (head_force_torque's target)
            def target(t, piece=piece):
                commanded = target_state(KINK_PATH, 0.04, t, piece.time(t))
                return abs(gains.angular_velocity_gain * commanded.angular_velocity)
        assert target(7.5) == pytest.approx(arch, rel=1e-12)      # no interval told: the time's own side
        piece.begin_interval(6.0, 7.5)
        assert target(7.5) == pytest.approx(arch, rel=1e-12) and target(7.5 - 1e-10) == pytest.approx(arch, rel=1e-9)
        piece.begin_interval(7.5, 9.0)
        assert target(7.5) == 0.0 and target(8.0) == 0.0
        assert target(7.5 - 1e-10) < 1e-10 * arch      # also where Exudyn ends a call 1e-10 early: the line's rate
        piece.begin_interval(4.5, 6.0)                            # no jump at either end: the time itself
        assert piece.time(4.5) == 4.5 and piece.time(6.0) == 6.0
    for args, match in [((6.0, 6.0), "t_end must be > t_start, got t_start=6.0, t_end=6.0"),
                        ((float("nan"), 7.5), "t_start must be finite, got nan")]:
        with pytest.raises(fb.ParameterError, match=match):
            piece.begin_interval(*args)
    with pytest.raises(fb.ParameterError, match=r"break_times must be finite times, got \[inf\]"):
        type(piece)([float("inf")])


def test_a_fixed_step_solver_keeps_its_order_through_the_kink():
    """RK44 at a fixed step: with the target's piece per interval the head converges at fourth order through the
    kink; with the time's own side at the breakpoint (one stage on the wrong side) at first order."""
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1, t_end=12.0, output_step=1.5, substrate=KINK_PATH,
                           speed=0.04)
    reference = fb.simulate(sc.replace(rtol=1e-12, atol=1e-14), "galerkin")

    def head_error(step, pieces):
        system = build_system(sc, solver="DOPRI5", hold_tolerance=1e-12)
        watch = system.following.watchers if pieces else (system.following.hold,)
        states = integrate_trusted(system.mbs, system.items, sc.output_times(), 0.0, step, "RK44", 10 ** 6,
                                   breakpoints=sc.breakpoint_times(), watch=watch)
        return agreement(reference, _solution(sc, system, "RK44", states, 0.0, {})).head

    coarse, fine = head_error(0.02, True), head_error(0.01, True)
    assert fine < 1e-8 and coarse / fine > 12.0              # measured 8.4e-8 -> 3.4e-9 (25x)
    one_sided = head_error(0.02, False), head_error(0.01, False)
    assert one_sided[1] > 1e-6 and one_sided[0] / one_sided[1] < 2.5    # measured 8.3e-6 -> 4.2e-6


def test_the_hold_refresh_is_chained_and_an_unhooked_one_fails_loudly():
    beam = fb.paper_beam()
    calls = []
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    mbs.SetPostStepUserFunction(lambda mbs_, t: calls.append(t) or True)
    items = add_float_beam(mbs, beam, fb.modal_basis(beam, 1), position=(0.0, 0.0), angle=0.0)
    following = add_path_following(mbs, items, fb.StraightLine((0.0, 0.0), (50.0, 0.0)), fb.ControlGains(), 0.05,
                                   shape_feedback="nodal")
    assert following.closest_points == "hold" and following.hold is following.shape_force
    mbs.Assemble()
    integrate(mbs, items, np.linspace(0.0, 2.0, 5), watch=(following.hold,))
    assert len(calls) > 20 and following.hold.refreshes > 2          # the user's post-step ran, and ours
    def unhooked(shape):
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        items = add_float_beam(mbs, beam, fb.modal_basis(beam, 1), position=(0.0, 0.0), angle=0.0)
        following = add_path_following(mbs, items, fb.StraightLine((0.0, 0.0), (50.0, 0.0)), fb.ControlGains(),
                                       0.05, shape_feedback=shape)
        mbs.SetPostStepUserFunction(lambda mbs_, t: True)               # replaces the refresh
        mbs.Assemble()
        return SC, mbs, items, following

    for shape in ("modal", "nodal"):
        SC, mbs, items, following = unhooked(shape)
        with pytest.raises(fb.SolverError, match="last refreshed at t = 0.0 and the run reached t = 20; its "
                                                 "post-step function was replaced"):
            integrate(mbs, items, np.linspace(0.0, 20.0, 3), watch=(following.hold,))
        SC, mbs, items, following = unhooked(shape)
        with pytest.raises(fb.SolverError, match="non-finite|failed"):   # unwatched: the stale loads turn NaN
            integrate(mbs, items, np.linspace(0.0, 40.0, 3))


def test_hold_schedule_windows():
    schedule = HoldSchedule(1e-7, 0.01, 1.0, s_breaks=(10.0,), t_breaks=(5.0,), speed=0.03)
    s, rate = np.array([2.0, 3.0]), np.array([0.03, 0.03])
    assert schedule.window(0.0, None, 0.0, s, rate) == 0.01                       # the first window
    assert schedule.window(0.01, 0.01, 1e-12, s, rate) == pytest.approx(0.02)    # grows at most 2x
    assert schedule.window(0.03, 0.02, 1e-7, s, rate) == pytest.approx(0.018)    # at the tolerance: 0.9 tau
    for _ in range(8):
        schedule.window(1.0, 0.1, 1e-12, s, rate)
    assert schedule.window(4.9, 1.0, 1e-12, s, rate) == pytest.approx(0.1)       # ends at the target's breakpoint
    assert schedule.window(5.0, 0.1, 1e-12, s, rate) == pytest.approx(1.0)       # and is back at once
    near = np.array([9.99, 3.0])                                                  # 0.01 before the jump: just after
    assert schedule.window(6.0, 0.8, 1e-12, near, rate) == pytest.approx(0.01 / 0.03 * 1.001)
    with pytest.raises(fb.ParameterError, match="max_window must be >= min_window=0.1, got 0.01"):
        HoldSchedule(1e-7, 0.1, 0.01)


def test_section_head_in_cxx_equals_the_python_loads():
    """The symbolic section head (force on the head axis point; the torque's linear part as a GenericODE2 and its
    target part as loads) and the Python one (a force and a couple on the head nodes) apply the same law."""
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1, t_end=0.2, output_step=0.05, head_feedback="section",
                           **OFFSET)
    common = dict(solver="DOPRI5", tolerance=1e-10, closest_points="stage")
    symbolic = exudyn_simulate(sc, head_loads="symbolic", **common)
    python = exudyn_simulate(sc, head_loads="python", **common)
    assert (symbolic.info.details["head_loads"], python.info.details["head_loads"]) == ("symbolic", "python")
    agree = agreement(python, symbolic)
    assert agree.head < 1e-9 and agree.theta < 1e-9 and agree.modal_absolute < 1e-9, agree
    assert np.abs(python.modal).max() > 1e-4        # the section PD did deform the head


def test_the_stiff_variant_runs_where_the_explicit_solver_stopped():
    """n = 3, section/nodal from the offset start: DOPRI5 reached its minimum step at t = 0 and failed at
    t = 0.05 (issue 12); the default implicit path runs through."""
    sc = fb.paper_scenario(deformation="dynamic", n_modes=3, head_feedback="section", shape_feedback="nodal",
                           t_end=1.0, rtol=1e-10, **OFFSET)
    sol = exudyn_simulate(sc)
    assert sol.info.method == "GeneralizedAlpha" and sol.t[-1] == 1.0
    assert np.all(np.isfinite(sol.modal)) and np.abs(sol.modal).max() > 1e-4
