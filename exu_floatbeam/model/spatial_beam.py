"""The spatial beam's parameters: the planar beam's plus a second bending plane and torsion.

The section is doubly symmetric about the body axes e2 and e3 (no product of inertia, the centroid and the
shear centre on the axis). In the paper's units (length l, force k A G, time t_bar, eq. (6)) the spatial
Timoshenko beam has, besides the planar beam's unit mass per length, axial stiffness ``alpha1``, unit shear
stiffness and the bending stiffness ``alpha1 alpha2`` and rotary inertia ``alpha2`` of the e1-e2 plane
(``alpha2 = I2 / (A l^2)``, ``I2 = int X2^2 dA``, the planar beam's second moment):

* the second bending plane e1-e3: bending stiffness ``alpha1 alpha3``, rotary inertia ``alpha3``,
  ``alpha3 = I3 / (A l^2)``, ``I3 = int X3^2 dA``; the shear stiffness is 1 as in the first plane (one shear
  correction factor for both, exact for a circle or a square);
* torsion: stiffness ``alpha_t = G J / (k G A l^2) = J / (k A l^2)`` (``J`` the torsion constant) and the
  polar rotary inertia ``alpha2 + alpha3`` (the polar moment of the section, ``I2 + I3``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from .._validate import instance, known_fields, positive
from ..errors import ParameterError
from ..parameters import BeamParameters


@dataclass(frozen=True, kw_only=True)
class SpatialBeamParameters:
    """A uniform Timoshenko beam in space with a doubly symmetric section.

    Parameters
    ----------
    planar : BeamParameters
        Length, E, G, k, density, area and ``second_moment = I2 = int X2^2 dA`` (bending in the e1-e2 plane,
        the planar model's plane).
    second_moment_3 : float, optional
        ``I3 = int X3^2 dA``: bending in the e1-e3 plane [length^4]; default ``I2`` (a circle, a square).
    torsion_constant : float, optional
        Saint-Venant torsion constant ``J`` [length^4]; default the polar moment ``I2 + I3`` (exact for a
        circular or annular section, an upper bound for others: a square has ``J = 0.84 (I2 + I3)``).
    """

    planar: BeamParameters
    second_moment_3: float | None = None
    torsion_constant: float | None = None

    def __post_init__(self) -> None:
        instance("planar", self.planar, BeamParameters)
        i3 = self.planar.second_moment if self.second_moment_3 is None else self.second_moment_3
        object.__setattr__(self, "second_moment_3", positive("second_moment_3", i3))
        j = self.planar.second_moment + self.second_moment_3 if self.torsion_constant is None \
            else self.torsion_constant
        object.__setattr__(self, "torsion_constant", positive("torsion_constant", j))
        self.plane(3)        # the second plane's slenderness is checked as the first one's

    @classmethod
    def nondimensional(cls, *, alpha1: float, alpha2: float, alpha3: float | None = None,
                       torsional_stiffness: float | None = None) -> SpatialBeamParameters:
        """The beam from its nondimensional numbers (the planar :meth:`BeamParameters.nondimensional` and two more).

        Parameters
        ----------
        alpha1, alpha2 : float
            ``E / (k G)`` and ``I2 / (A l^2)`` (> 0).
        alpha3 : float, optional
            ``I3 / (A l^2)`` (> 0); default ``alpha2``.
        torsional_stiffness : float, optional
            ``alpha_t = J / (k A l^2)`` (> 0); default ``alpha2 + alpha3`` (a circular section with k = 1).

        Returns
        -------
        SpatialBeamParameters
        """
        planar = BeamParameters.nondimensional(alpha1=alpha1, alpha2=alpha2)
        a3 = alpha2 if alpha3 is None else positive("alpha3", alpha3)
        j = a3 + alpha2 if torsional_stiffness is None else positive("torsional_stiffness", torsional_stiffness)
        return cls(planar=planar, second_moment_3=a3, torsion_constant=j)

    @classmethod
    def circular(cls, planar: BeamParameters) -> SpatialBeamParameters:
        """The spatial beam of a circular (or annular) section with the planar beam's ``I``: ``I3 = I``, ``J = 2 I``.

        Parameters
        ----------
        planar : BeamParameters

        Returns
        -------
        SpatialBeamParameters
        """
        instance("planar", planar, BeamParameters)
        return cls(planar=planar, second_moment_3=planar.second_moment, torsion_constant=2.0 * planar.second_moment)

    @property
    def alpha1(self) -> float:
        """``E / (k G)`` (the planar beam's)."""
        return self.planar.alpha1

    @property
    def alpha2(self) -> float:
        """``I2 / (A l^2)``: rotary inertia of the e1-e2 plane (the planar beam's)."""
        return self.planar.alpha2

    @property
    def alpha3(self) -> float:
        """``I3 / (A l^2)``: rotary inertia of the e1-e3 plane."""
        p = self.planar
        return self.second_moment_3 / (p.area * p.length ** 2)

    @property
    def torsional_stiffness(self) -> float:
        """``alpha_t = G J / (k G A l^2)``: torsional stiffness in the paper's units."""
        p = self.planar
        return self.torsion_constant / (p.shear_correction * p.area * p.length ** 2)

    @property
    def polar_inertia(self) -> float:
        """``alpha2 + alpha3``: the polar rotary inertia per unit length and mass."""
        return self.alpha2 + self.alpha3

    def plane(self, index: int) -> BeamParameters:
        """The planar beam of one bending plane: 2 (e1-e2, the planar model's) or 3 (e1-e3).

        Parameters
        ----------
        index : {2, 3}

        Returns
        -------
        BeamParameters
        """
        if index == 2:
            return self.planar
        if index == 3:
            return dataclasses.replace(self.planar, second_moment=self.second_moment_3)
        raise ParameterError(f"index must be 2 or 3 (the bending plane e1-e2 or e1-e3), got {index!r}")

    @property
    def torsion_frequency_scale(self) -> float:
        """``sqrt(alpha_t / (alpha2 + alpha3))``: the free-free torsional frequencies are ``k pi`` times it."""
        return math.sqrt(self.torsional_stiffness / self.polar_inertia)

    def to_dict(self) -> dict:
        """Plain dict of the constructor arguments (JSON-serializable).

        Returns
        -------
        dict
        """
        return {"planar": self.planar.to_dict(), "second_moment_3": self.second_moment_3,
                "torsion_constant": self.torsion_constant}

    @classmethod
    def from_dict(cls, data: dict) -> SpatialBeamParameters:
        """Inverse of :meth:`to_dict`.

        Parameters
        ----------
        data : dict

        Returns
        -------
        SpatialBeamParameters
        """
        d = dict(known_fields(cls, data, "SpatialBeamParameters"))
        if isinstance(d.get("planar"), dict):
            d["planar"] = BeamParameters.from_dict(d["planar"])
        return cls(**d)


def paper_spatial_beam() -> SpatialBeamParameters:
    """The paper's beam (``alpha1 = 3.12``, ``alpha2 = 1/1200``) as a spatial beam of a circular section.

    ``alpha3 = alpha2``; the torsion constant of a circle, ``J = 2 I``, with the paper's ``k = 5/6`` gives
    ``alpha_t = J / (k A l^2) = 2 alpha2 / k = 2.4 alpha2``.

    Returns
    -------
    SpatialBeamParameters
    """
    from ..parameters import paper_beam
    planar = paper_beam()
    return SpatialBeamParameters.nondimensional(alpha1=planar.alpha1, alpha2=planar.alpha2,
                                                torsional_stiffness=2.0 * planar.alpha2 * 6.0 / 5.0)
