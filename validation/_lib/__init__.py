"""What the validation scripts share (not part of the package).

* :mod:`validation._lib.reference_beam`: the independent reference, a fine ``ObjectBeamGeometricallyExact2D``
  mesh in Exudyn under the physical feedback;
* :mod:`validation._lib.mesh_comparison`: the scenario the reduced body and the mesh share, the compared axis
  points and their errors;
* :mod:`validation._lib.publish`: the output folders (``results/validation/``, or the tracked
  ``validation/out/`` with ``--publish``), the common command line and atomic writes.
"""
