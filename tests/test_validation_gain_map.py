"""validation/gain_map.py: the fast gain map runs through sweep() and renders its tables and heat maps."""
import numpy as np


def test_gain_map_fast(load_script, tmp_path):
    mod = load_script("validation", "gain_map")
    r = mod.compute(fast=True)
    res = r["result"]
    assert len(res) == 4 and res.counts()["ok"] == 4
    assert np.all(res.column("peak_error_before_e1") > 0.0)
    assert r["csv"].startswith(b"run_id,status,gains.position_gain,gains.velocity_gain,")
    text = mod.markdown(r)
    assert "| kappa_bar_d \\ kappa_d | 1 | 2 |" in text and "4 points (4 ok" in text
    fig = mod.figure(r)
    assert len(fig.axes) == 6                      # three maps and their colour bars
    from exu_floatbeam.sweeps import save_figure
    assert save_figure(fig, tmp_path / "g.png").stat().st_size > 10000
