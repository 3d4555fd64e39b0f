"""Deprecation helpers: old argument names and positional physics arguments keep working, with a warning."""

from __future__ import annotations

import dataclasses
import functools
import warnings

from .errors import FloatBeamDeprecationWarning, ParameterTypeError


def _rename(owner: str, kwargs: dict, aliases: dict[str, str], stacklevel: int, every: frozenset = frozenset()) -> None:
    """Move the values of old keyword names to the new ones (``every``: all field names of a dataclass)."""
    for old, new in aliases.items():
        if old in kwargs:
            if new in kwargs and not (every and every <= set(kwargs)):
                raise ParameterTypeError(f"{owner} got both {old}= and its replacement {new}=; give only {new}=")
            # with every field present this is dataclasses.replace(obj, old=value): the old name is the change
            warnings.warn(f"{owner}({old}=...) is deprecated; use {new}=", FloatBeamDeprecationWarning,
                          stacklevel=stacklevel)
            kwargs[new] = kwargs.pop(old)


def renamed_keywords(**aliases: str):
    """Decorator: accept the old keyword names ``aliases`` (old=new) of a function with a DeprecationWarning.

    Parameters
    ----------
    **aliases : str
        Old name = new name.

    Returns
    -------
    callable
        The decorator.
    """
    def decorate(func):
        @functools.wraps(func)
        def wrapper(*args, **kwargs):
            _rename(func.__name__, kwargs, aliases, stacklevel=3)
            return func(*args, **kwargs)
        return wrapper
    return decorate


def keyword_only_dataclass(cls=None, *, aliases: dict[str, str] | None = None):
    """Make a (keyword-only) dataclass accept positional arguments and old field names, with a DeprecationWarning.

    The dataclass is declared ``kw_only=True``; this wraps its ``__init__`` so that
    calls that worked before (positional arguments in field order, old names)
    still work and say what to write instead.

    Parameters
    ----------
    cls : type
        The dataclass.
    aliases : dict, optional
        Old field name -> new field name.

    Returns
    -------
    type
        ``cls`` with the wrapped ``__init__``.
    """
    aliases = dict(aliases or {})

    def wrap(klass):
        init = klass.__init__
        names = [f.name for f in dataclasses.fields(klass) if f.init]

        @functools.wraps(init)
        def __init__(self, *args, **kwargs):
            if args:
                if len(args) > len(names):
                    raise ParameterTypeError(f"{klass.__name__} takes at most {len(names)} arguments, "
                                             f"got {len(args)} positional")
                given = ", ".join(f"{n}=" for n in names[:len(args)])
                warnings.warn(f"positional arguments to {klass.__name__} are deprecated; pass them by name "
                              f"({given})", FloatBeamDeprecationWarning, stacklevel=2)
                for name, value in zip(names, args):
                    if name in kwargs:
                        raise ParameterTypeError(f"{klass.__name__} got {name} both by position and by name")
                    kwargs[name] = value
            _rename(klass.__name__, kwargs, aliases, stacklevel=3, every=frozenset(names))
            init(self, **kwargs)

        klass.__init__ = __init__
        return klass

    return wrap if cls is None else wrap(cls)


def deprecated_attribute(name: str, replacement: str, getter):
    """A read-only property ``name`` that warns and returns ``getter(self)`` (its replacement ``replacement``).

    Parameters
    ----------
    name : str
        The old attribute.
    replacement : str
        What to use instead (named in the warning).
    getter : callable
        ``getter(self)`` gives the value.

    Returns
    -------
    property
    """
    def fget(self):
        warnings.warn(f"{type(self).__name__}.{name} is deprecated; use {replacement}", FloatBeamDeprecationWarning,
                      stacklevel=2)
        return getter(self)
    return property(fget, doc=f"Deprecated: use {replacement}.")
