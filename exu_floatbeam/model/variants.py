"""The base of the model's variant objects: one small class per choice the model offers.

A variant family (head feedback, shape feedback, deformation, basis, elastic
law) is an abstract subclass of :class:`Variant` with its own registry; each
concrete subclass sets ``name`` and is registered under it. Public entry points
accept the name (``Scenario(head_feedback="section")``), an instance, or (for
variants with parameters) a dict ``{"name": ..., **parameters}``, and convert it
once with :meth:`Variant.resolve`. Engines then ask the object for what they
need instead of branching on strings. A variant equals its name, so
``scenario.head_feedback == "section"`` keeps working.
"""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

from ..errors import ParameterError, ParameterTypeError


class Variant:
    """A named model choice; concrete subclasses set ``name`` and may be frozen dataclasses with parameters."""

    name: ClassVar[str] = ""
    _registry: ClassVar[dict[str, type[Variant]]]

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if "_registry" in cls.__dict__:      # a family base: starts its own registry
            return
        if cls.__dict__.get("name") and cls.__dict__.get("listed", True):
            cls._registry[cls.name] = cls

    # ------------------------------------------------------------ identity
    def _parameters(self) -> dict:
        if dataclasses.is_dataclass(self):
            return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        return {}

    def __eq__(self, other: Any) -> bool:
        if isinstance(other, str):
            return not self._parameters() and other == self.name
        return type(other) is type(self) and other._parameters() == self._parameters()

    def __hash__(self) -> int:
        return hash(self.name)

    def __str__(self) -> str:
        return self.name

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self._parameters().items())
        return f"{type(self).__name__}({args})"

    def to_dict(self) -> str | dict:
        """The name, or ``{"name": name, **parameters}`` for a variant with parameters (JSON-serializable).

        Returns
        -------
        str or dict
        """
        params = self._parameters()
        return {"name": self.name, **params} if params else self.name

    # ----------------------------------------------------------- conversion
    @classmethod
    def names(cls) -> tuple[str, ...]:
        """Registered names of this family, in registration order.

        Returns
        -------
        tuple of str
        """
        return tuple(cls._registry)

    @classmethod
    def resolve(cls, argument: str, value: Any) -> Variant:
        """The variant of this family that ``value`` names (a name, a dict with ``"name"``, or an instance).

        Parameters
        ----------
        argument : str
            The argument's name, for the error message.
        value : str, dict or Variant
            What the user passed.

        Returns
        -------
        Variant
            An instance of a subclass of ``cls``.
        """
        if isinstance(value, cls):
            return value
        options = ", ".join(map(repr, cls.names()))
        if isinstance(value, dict) and isinstance(value.get("name"), str):
            name, params = value["name"], {k: v for k, v in value.items() if k != "name"}
        elif isinstance(value, str):
            name, params = value, {}
        else:
            raise ParameterTypeError(f"{argument} must be one of {options} or a {cls.__name__}, "
                                     f"got {type(value).__name__} {value!r}")
        if name not in cls._registry:
            raise ParameterError(f"{argument} must be one of {options} or a {cls.__name__}, got {name!r}")
        try:
            return cls._registry[name](**params)
        except TypeError as err:
            raise ParameterTypeError(f"{argument}={value!r}: {err}") from err
