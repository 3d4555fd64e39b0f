"""Every public callable documents its arguments in a numpydoc Parameters section (after python-control's
docstrings_test.py): a new function without one, or a renamed argument left undocumented, fails here."""
import importlib
import inspect
import pkgutil
import re

import pytest

import exu_floatbeam


def _public_modules():
    for info in pkgutil.walk_packages(exu_floatbeam.__path__, "exu_floatbeam."):
        if any(part.startswith("_") for part in info.name.split(".")):
            continue
        yield importlib.import_module(info.name)


def _callables():
    seen = set()
    for module in _public_modules():
        exported = set(getattr(module, "__all__", ()))
        for name, obj in vars(module).items():
            if name.startswith("_") or not (getattr(obj, "__module__", None) == module.__name__ or name in exported):
                continue
            if inspect.isfunction(obj) and obj not in seen:
                seen.add(obj)
                yield f"{module.__name__}.{name}", obj
            elif inspect.isclass(obj) and obj not in seen:
                seen.add(obj)
                for attr, member in vars(obj).items():
                    if not attr.startswith("_") and inspect.isfunction(member):
                        yield f"{module.__name__}.{name}.{attr}", member
                    elif isinstance(member, classmethod) and not attr.startswith("_"):
                        yield f"{module.__name__}.{name}.{attr}", member.__func__


def _documented(doc: str, parameter: str) -> bool:
    section = doc.split("Parameters\n", 1)[1]
    section = re.split(r"\n\s*(Returns|Raises|Yields|Notes|Examples|Attributes)\n\s*-+", section)[0]
    names = set()
    for line in section.splitlines():
        head = line.split(" : ")[0].strip() if " : " in line else line.strip()
        if re.fullmatch(r"\**[A-Za-z_][\w, *]*", head):
            names |= {n.strip().lstrip("*") for n in head.split(",")}
    return parameter in names


CALLABLES = sorted(_callables(), key=lambda item: item[0])


def test_the_walk_finds_the_api():
    names = {name for name, _ in CALLABLES}
    assert {"exu_floatbeam.simulation.simulate", "exu_floatbeam.exudyn_model.add_path_following",
            "exu_floatbeam.model.body.FloatingBody.mass_matrix", "exu_floatbeam.substrate.Curve.closest"} <= names
    assert len(names) > 150


@pytest.mark.parametrize("name, func", CALLABLES, ids=[name for name, _ in CALLABLES])
def test_public_callable_documents_its_parameters(name, func):
    parameters = [p.name for p in inspect.signature(func).parameters.values()
                  if p.name not in ("self", "cls") and p.kind is not p.VAR_POSITIONAL]
    doc = inspect.getdoc(func) or ""
    if not parameters or doc.startswith("See "):
        return
    assert "Parameters\n----------" in doc, f"{name} has no numpydoc Parameters section"
    missing = [p for p in parameters if not _documented(doc, p) and not _documented(doc, "**" + p)]
    assert not missing, f"{name} does not document {missing}"
