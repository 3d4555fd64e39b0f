"""What mesh nodes cost in Exudyn's ObjectFFRFreducedOrder: the plug-in's lean mesh against one with the point cloud.

The body's inertia invariants are handed to Exudyn directly, so the mesh needs only the nodes that markers use
(one per station on the axis, the head section's two; ``exudyn_model/body.py``). This script times the same
scenes with the point cloud's two rows added to the mesh (the nodes that surface triangles on the object would
need) and prints both wall times, their ratio and the largest difference of the angle (the extra nodes carry no
mass: it must be zero). The viewer's surface is therefore drawn by a ground object's graphics user function
(``exudyn_model/graphics.py``).

    python bench/bench_exudyn_mesh.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import exu_floatbeam as fb
import exu_floatbeam.exudyn_model.body as body_module


def _with_cloud(lean):
    def mesh(body):
        positions, shapes = lean(body)
        return (np.vstack([positions, body.local_positions]), np.concatenate([shapes, np.asarray(body.shapes)]))
    return mesh


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per mesh (least wall time reported)")
    args = parser.parse_args(argv)
    lean = body_module.mesh_nodes
    cases = {
        "paper n=1, t in [0, 100]": fb.paper_scenario(deformation="dynamic", n_modes=1, t_end=100.0),
        "section/nodal krylov/exact_strain n=4, t in [0, 30]": fb.paper_scenario(
            deformation="dynamic", n_modes=4, t_end=30.0, head_feedback="section", shape_feedback="nodal",
            basis="krylov", elastic="exact_strain", initial_head_offset=(0.0, 0.02), initial_angle_offset=0.03),
    }
    print(f"load average {os.getloadavg()[0]:.2f}")
    try:
        for name, scenario in cases.items():
            walls, theta = {"lean": [], "cloud": []}, {}
            fb.simulate(scenario, engine="exudyn")          # warm-up: numba compilation, caches
            for _ in range(args.repeat):
                for label, mesh in (("lean", lean), ("cloud", _with_cloud(lean))):
                    body_module.mesh_nodes = mesh
                    start = time.perf_counter()
                    sol = fb.simulate(scenario, engine="exudyn")
                    walls[label].append(time.perf_counter() - start)
                    theta[label] = np.asarray(sol.theta)
            lean_s, cloud_s = min(walls["lean"]), min(walls["cloud"])
            print(f"{name}: lean mesh {lean_s:.3f} s, with the cloud {cloud_s:.3f} s, ratio={cloud_s / lean_s:.2f}, "
                  f"max |d theta| {np.abs(theta['lean'] - theta['cloud']).max():.1e}")
    finally:
        body_module.mesh_nodes = lean
    print(f"load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
