"""The Exudyn engine's warm-up (``exu-floatbeam warm-up``): it compiles or loads the kernels its runs call."""

from __future__ import annotations

import pytest

pytest.importorskip("exudyn")

from exu_floatbeam.exudyn_model.warm_up import _scenes, kernels_cached, warm_up  # noqa: E402
from exu_floatbeam.kernels import hold_step  # noqa: E402
from exu_floatbeam.kernels.spatial_rhs import exudyn_feedback  # noqa: E402


def test_the_warm_up_loads_the_held_and_spatial_kernels_and_is_quiet_once_cached():
    lines = []
    spent = warm_up(announce=lines.append)
    assert spent > 0.0
    assert kernels_cached() is True
    # the entry points Python calls are now compiled or loaded in this process
    assert hold_step.post_newton_step.signatures and hold_step.hand_over.signatures
    assert exudyn_feedback.signatures
    again = []
    warm_up(announce=again.append)
    assert again == []


def test_the_warm_up_scenes_cover_the_held_the_per_stage_and_the_spatial_path():
    names = [name for name, _ in _scenes()]
    assert names == ["held loads", "per-stage loads", "spatial body"]
    held, per_stage, spatial = (sc for _, sc in _scenes())
    assert held.head_feedback.name == "section" and per_stage.head_feedback.name == "frame"
    assert held.plane_friction is not None and held.elastic.name == "exact_strain"
    assert spatial.t_end <= 0.05
