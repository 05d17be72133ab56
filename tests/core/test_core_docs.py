"""The public core documents itself: numpydoc docstrings, type hints, and Examples that run.

Every name a domain package lists in ``__all__`` (and every name of the
``maths.quaternions`` namespace) is checked here: functions and classes carry
the numpydoc sections a reader needs, their signatures carry type hints, and
each Examples section runs as a doctest under both numpy 1.26 and numpy 2, so
its printed output must read the same in both (``print``, ``float`` or
``.tolist()`` rather than a bare numpy scalar).
"""

import doctest
import importlib
import inspect
import re

import numpy as np
import pytest

PACKAGES = ["maths", "curves", "bounds", "kinematics", "optimize", "noise", "dynamics", "camera", "io"]


def public_objects(package_name):
    """``(qualified name, object)`` of the package's public functions and classes."""
    package = importlib.import_module(f"animtools.{package_name}")
    found = []
    namespaces = [(f"{package_name}", package)]
    if package_name == "maths":
        namespaces.append(("maths.quaternions", package.quaternions))
    for prefix, namespace in namespaces:
        for name in namespace.__all__:
            value = getattr(namespace, name)
            if inspect.isfunction(value) or inspect.isclass(value):
                found.append((f"{prefix}.{name}", value))
    return found


def section(docstring, title):
    return re.search(rf"^\s*{title}\n\s*-{{{len(title)}}}\s*$", docstring, re.MULTILINE) is not None


def parameters(function):
    try:
        signature = inspect.signature(function)
    except (TypeError, ValueError):
        return []
    return [p for name, p in signature.parameters.items() if name not in ("self", "cls")]


def is_named_tuple(cls):
    return issubclass(cls, tuple) and hasattr(cls, "_fields")


def missing_sections(name, value):
    doc = inspect.getdoc(value) or ""
    missing = []
    if not doc:
        return ["a docstring"]
    if inspect.isclass(value):
        if is_named_tuple(value) or (hasattr(value, "__dataclass_fields__")):
            wanted = ["Attributes"]
        elif parameters(value.__init__):
            wanted = ["Parameters"]
        else:
            wanted = []
    else:
        wanted = ["Parameters"] if parameters(value) else []
        if not inspect.isgeneratorfunction(value):
            wanted.append("Returns")
    wanted.append("Examples")
    missing += [title for title in wanted if not section(doc, title)]
    if section(doc, "Examples") and ">>>" not in doc.split("Examples", 1)[1]:
        missing.append("a runnable example")
    return missing


def unannotated(value):
    functions = [value]
    if inspect.isclass(value):
        if is_named_tuple(value) or hasattr(value, "__dataclass_fields__"):
            return [f"field {f}" for f in getattr(value, "_fields", ()) if f not in value.__annotations__]
        functions = [value.__init__] if "__init__" in vars(value) else []
    bare = []
    for function in functions:
        signature = inspect.signature(function)
        for name, p in signature.parameters.items():
            if name in ("self", "cls"):
                continue
            if p.annotation is inspect.Parameter.empty:
                bare.append(name)
        if not inspect.isclass(value) and signature.return_annotation is inspect.Signature.empty:
            bare.append("the return value")
    return bare


@pytest.mark.parametrize("package_name", PACKAGES, ids=[f"package_{p}" for p in PACKAGES])
def test_public_functions_and_classes_have_numpydoc_docstrings(package_name):
    problems = {name: missing for name, value in public_objects(package_name)
                if (missing := missing_sections(name, value))}
    assert not problems, "\n".join(f"{name} lacks {', '.join(missing)}" for name, missing in problems.items())


@pytest.mark.parametrize("package_name", PACKAGES, ids=[f"package_{p}" for p in PACKAGES])
def test_public_signatures_have_type_hints(package_name):
    problems = {name: bare for name, value in public_objects(package_name) if (bare := unannotated(value))}
    assert not problems, "\n".join(f"{name}: no hint on {', '.join(bare)}" for name, bare in problems.items())


@pytest.mark.parametrize("package_name", PACKAGES, ids=[f"package_{p}" for p in PACKAGES])
def test_examples_run_as_doctests(package_name):
    package = importlib.import_module(f"animtools.{package_name}")
    finder = doctest.DocTestFinder(recurse=True)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tests = finder.find(package, f"animtools.{package_name}", globs={"np": np, package_name: package})
    for name, value in public_objects(package_name):
        tests += finder.find(value, name, globs={"np": np, package_name: package}, module=False)
    seen = set()
    for test in tests:
        if test.examples and (test.name, test.lineno) not in seen:
            seen.add((test.name, test.lineno))
            runner.run(test)
    failed, attempted = runner.summarize(verbose=False)
    assert attempted > 0, f"animtools.{package_name} has no examples"
    assert failed == 0, f"{failed} of {attempted} examples in animtools.{package_name} failed (output above)"
