"""Exudyn 1.13.6: a symbolic ``forceUserFunction`` of an ``ObjectGenericODE2`` or ``ObjectFFRFreducedOrder`` sees
coordinate vectors of length 0 while it is recorded.

    python bench/exudyn_limits/symbolic_force.py            # both items, each in its own subprocess
    python bench/exudyn_limits/symbolic_force.py --one generic|ffrf

The force returns ``[-q[0], 0, ...]``. Measured with exudyn 1.13.6, for both items: during recording
``len(q) = len(q_t) = 0`` and ``q[0]`` raises ``exudyn.exudynCPP.InternalError: VectorExpressionBase::operator[]
index out of range`` (exit 1). The cause, in the installed ``exudyn/advancedUtilities.py``
(``ConvertFunctionToSymbolic``): arguments typed ``StdVector`` become ``exudyn.symbolic.Vector(name, [0.] * l)``
with l = 0 (only ``StdVector3D``/``StdVector6D`` get 3/6 entries); the right length would hit the 8-entry crash of
``symbolic_vector.py`` for any body of 8 or more coordinates.
"""

import subprocess
import sys

import numpy as np


def _generic(mbs, exu, eii):
    node = mbs.AddNode(eii.NodeGenericODE2(numberOfODE2Coordinates=2, referenceCoordinates=[0.0, 0.0],
                                           initialCoordinates=[1.0, 0.0], initialCoordinates_t=[0.0, 0.0]))
    obj = mbs.AddObject(eii.ObjectGenericODE2(nodeNumbers=[node], massMatrix=exu.MatrixContainer(np.eye(2))))
    return obj, "ObjectGenericODE2", 2


def _ffrf(mbs, exu, eii):
    """A three-node FFRF body with one mode, its invariants from exudyn.FEM."""
    import scipy.sparse as sp
    from exudyn.FEM import FEMinterface, ObjectFFRFreducedOrderInterface

    fem = FEMinterface()
    fem.nodes = {"Position": np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.1, 0.0]])}
    fem.massMatrix = sp.csr_matrix(np.eye(9))
    fem.stiffnessMatrix = sp.csr_matrix(np.eye(9))
    fem.modeBasis = {"matrix": np.array([[0, 1, 0, 0, -1, 0, 0, 0, 0]], float).T, "type": "NormalModes"}
    cms = ObjectFFRFreducedOrderInterface(fem, rigidBodyNodeType=exu.NodeType.RotationRxyz)
    handles = cms.AddObjectFFRFreducedOrder(mbs)
    mbs.SetNodeParameter(handles["nGenericODE2"], "initialCoordinates", [1.0])
    return handles["oFFRFreducedOrder"], "ObjectFFRFreducedOrder", 7


def one(kind: str) -> None:
    """The reproduction for one item type ("generic" or "ffrf")."""
    import exudyn as exu
    import exudyn.itemInterface as eii
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    mbs = exu.SystemContainer().AddSystem()
    obj, item, size = (_generic if kind == "generic" else _ffrf)(mbs, exu, eii)

    def force(mbs, t, itemNumber, q, q_t):
        print(f"recording: len(q) = {len(q)}, len(q_t) = {len(q_t)}", flush=True)
        return [-q[0]] + [0.0] * (size - 1)

    exu.symbolic.SetRecording(True)
    symbolic = CreateSymbolicUserFunction(mbs, force, "forceUserFunction", itemTypeName=item)
    mbs.SetObjectParameter(obj, "forceUserFunction", symbolic)
    mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.solution.writeSolutionToFile = False
    settings.timeIntegration.verboseMode = 0
    settings.timeIntegration.endTime = 0.01
    settings.timeIntegration.numberOfSteps = 1
    mbs.SolveDynamic(settings)
    print(f"solved: q = {mbs.systemData.GetODE2Coordinates()}", flush=True)


def main() -> int:
    if len(sys.argv) == 3 and sys.argv[1] == "--one":
        one(sys.argv[2])
        return 0
    import exudyn as exu

    print(f"exudyn {exu.__version__}")
    for kind in ("generic", "ffrf"):
        done = subprocess.run([sys.executable, __file__, "--one", kind], capture_output=True, text=True)
        lines = [line for line in (done.stdout + done.stderr).strip().splitlines() if line.strip()]
        shown = [line for line in lines if line.startswith("recording") or "Error" in line][:2]
        print(f"{kind}: exit code {done.returncode}; " + " | ".join(shown), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
