"""Every public argument is documented, and every documented argument exists.

Modelled on python-control's ``control/tests/docstrings_test.py``. For each
public module of the package (found on disk with pkgutil, so a broken module
is a failing test rather than a collection error), each public function and
class defined in it, each public method written in such a class and each
class's written ``__init__``: the names of the Google-style ``Args:`` section
(for ``__init__`` also the class docstring's ``Args:``/``Parameters:``) must
be the parameters of the signature. ``self``, ``cls``, ``*args``, ``**kwargs``
and parameters with a leading underscore need no entry.

Left out on purpose: methods inherited from pydrake or other modules, and the
``__init__`` that ``@dataclass`` or ``NamedTuple`` generates (its fields are
documented by a comment each, as the style guide asks, not by an ``Args:``).
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import os
import pkgutil
import re
import sys
import traceback
from types import ModuleType

import pytest

PACKAGE = "drake_wmr"

SECTION_HEADER = re.compile(r"^(?P<indent>\s*)(?:Args|Arguments|Parameters):\s*$")
# "name: text", "name (type): text", "a, b: text", "*args: text"; the colon
# is followed by a space or ends the line, so "e.g.: x" or a URL is no entry.
ENTRY = re.compile(
    r"^(?P<names>\*{0,2}\w+(?:\s*,\s*\*{0,2}\w+)*)\s*(?:\(.*?\))?\s*:(?:\s|$)"
)
UNDOCUMENTED = {"self", "cls"}


def documented_names(docstring: str | None) -> list[str] | None:
    """The names listed in the ``Args:``/``Parameters:`` sections of a docstring.

    Args:
        docstring: a Google-style docstring, or None.

    Returns:
        The names in order (leading ``*`` removed), or None if the docstring
        has no such section.
    """
    if not docstring:
        return None
    names = None
    section_indent = entry_indent = None
    for line in inspect.cleandoc(docstring).splitlines():
        if not line.strip():
            continue
        indent = len(line) - len(line.lstrip())
        if section_indent is not None and indent <= section_indent:
            section_indent = None
        if section_indent is None:
            header = SECTION_HEADER.match(line)
            if header:
                section_indent = len(header["indent"])
                entry_indent = None
                names = [] if names is None else names
            continue
        if entry_indent is None:
            entry_indent = indent
        if indent > entry_indent:
            continue  # continuation of the entry above
        entry = ENTRY.match(line.strip())
        if entry:
            names += [n.strip().lstrip("*") for n in entry["names"].split(",")]
    return names


def module_names(package: str = PACKAGE) -> list[str]:
    """The package and its public modules, recursively, without importing them."""
    spec = importlib.util.find_spec(package)
    names = [package]
    for info in pkgutil.iter_modules(spec.submodule_search_locations):
        if info.name.startswith("_"):
            continue
        name = f"{package}.{info.name}"
        names += module_names(name) if info.ispkg else [name]
    return names


def import_modules() -> dict[str, ModuleType | str]:
    """Each module name -> the module, or the error that importing it raised."""
    modules = {}
    for name in module_names():
        try:
            modules[name] = importlib.import_module(name)
        except Exception as error:
            modules[name] = "".join(traceback.format_exception_only(error)).strip()
    return modules


def written_in(function, module: ModuleType) -> bool:
    """Whether ``function`` is written in the source file of ``module``."""
    code = getattr(inspect.unwrap(function), "__code__", None)
    return (
        function.__module__ == module.__name__
        and code is not None
        and os.path.realpath(code.co_filename) == os.path.realpath(module.__file__)
    )


def public_callables(module: ModuleType):
    """(qualified name, function, extra docstring) for each callable to check.

    The extra docstring is the class docstring, for ``__init__``.
    """
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
            continue
        if inspect.isfunction(obj) and obj.__name__ == name and written_in(obj, module):
            yield f"{module.__name__}.{obj.__qualname__}", obj, None
        elif inspect.isclass(obj) and obj.__name__ == name:
            for attr, member in vars(obj).items():
                if attr.startswith("_") and attr != "__init__":
                    continue
                if isinstance(member, (staticmethod, classmethod)):
                    member = member.__func__
                if (
                    inspect.isfunction(member)
                    and member.__qualname__.startswith(f"{obj.__qualname__}.")
                    and written_in(member, module)
                ):
                    extra = obj.__doc__ if attr == "__init__" else None
                    yield f"{module.__name__}.{member.__qualname__}", member, extra


def signature_names(function) -> tuple[set[str], set[str]]:
    """(the parameters that need an entry, all parameter names) of ``function``."""
    parameters = inspect.signature(function).parameters.values()
    variadic = (inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD)
    required = {
        p.name
        for p in parameters
        if p.kind not in variadic
        and p.name not in UNDOCUMENTED
        and not p.name.startswith("_")
    }
    return required, {p.name for p in parameters}


def docstring_mismatch(function, extra_docstring: str | None = None) -> str | None:
    """What is wrong with the documented arguments of ``function``, or None.

    Args:
        function: the function or method to check.
        extra_docstring: another docstring whose ``Args:`` also count (the
            class docstring, for ``__init__``).
    """
    sections = [documented_names(function.__doc__), documented_names(extra_docstring)]
    required, allowed = signature_names(function)
    if all(section is None for section in sections):
        if not required:
            return None
        return f"no Args: section; undocumented: {', '.join(sorted(required))}"
    documented = {name for section in sections if section for name in section}
    missing = sorted(required - documented)
    extra = sorted(documented - allowed)
    problems = []
    if missing:
        problems.append(f"missing: {', '.join(missing)}")
    if extra:
        problems.append(f"extra (not parameters): {', '.join(extra)}")
    return "; ".join(problems) or None


def callables_to_check(modules):
    """The parameters of the test: one per callable with arguments or an Args:."""
    params = []
    for module in modules.values():
        if isinstance(module, str):
            continue
        for qualname, function, extra in public_callables(module):
            try:
                required, _ = signature_names(function)
            except (TypeError, ValueError):
                required = {"<no signature>"}
            has_section = documented_names(function.__doc__) is not None or (
                documented_names(extra) is not None
            )
            if required or has_section:
                params.append(pytest.param(function, extra, id=qualname))
    return params


MODULES = import_modules()


@pytest.mark.parametrize("name", list(MODULES))
def test_module_imports(name):
    # A module that does not import cannot have its docstrings checked.
    error = MODULES[name]
    assert not isinstance(error, str), f"{name} does not import: {error}"


@pytest.mark.parametrize("function, extra_docstring", callables_to_check(MODULES))
def test_args_match_signature(function, extra_docstring):
    problem = docstring_mismatch(function, extra_docstring)
    assert problem is None, f"{function.__module__}.{function.__qualname__}: {problem}"


# The parser itself.


def test_parser_reads_plain_typed_and_grouped_entries():
    doc = """Summary.

    Args:
        t: time base (N,), s.
        band (float): the band, >= 0.
        q, q_r: poses (N, >=2), columns [x, y, ...]
            in m; a continuation line: with a colon.
        alpha,beta , gamma: exponents.
        shape (tuple(int, int)): nested parentheses.
        *args: forwarded.
        **kwargs: forwarded too.

    Returns:
        Array (N,), m.
    """
    assert documented_names(doc) == [
        "t",
        "band",
        "q",
        "q_r",
        "alpha",
        "beta",
        "gamma",
        "shape",
        "args",
        "kwargs",
    ]


def test_parser_without_a_section_returns_none():
    assert documented_names(None) is None
    assert documented_names("") is None
    assert documented_names("One line: no section.") is None
    assert documented_names("Summary.\n\n    Returns:\n        x: a value.\n") is None


def test_parser_reads_parameters_and_an_empty_section():
    assert documented_names("Summary.\n\nParameters:\n    x: one.\n") == ["x"]
    assert documented_names("Summary.\n\nArgs:\nReturns:\n    y: a value.") == []


def test_parser_stops_at_text_after_the_section():
    # Text at the header's indentation ends the section, even after a blank.
    doc = """Summary.

    Args:
        runs: the runs of one group.

    Returns claim -> {"held": ..., "why": text}.
    claim: not an argument.
    """
    assert documented_names(doc) == ["runs"]


def test_parser_reads_a_section_on_the_first_line_and_two_sections():
    doc = "Args:\n    a: one.\nRaises:\n    ValueError: bad.\nArgs:\n    b: two."
    assert documented_names(doc) == ["a", "b"]


def test_parser_ignores_prose_at_entry_indentation():
    doc = """Summary.

    Args:
        x: one.
        See ``y``: not an entry, nor is http://example.org.
    """
    assert documented_names(doc) == ["x"]


def _example(a, b, *args, _private=None, c=1, **kwargs):
    """Example.

    Args:
        a: one.
        d: not a parameter.
        kwargs: fine to document.
    """


def test_mismatch_lists_missing_and_extra_names_together():
    assert docstring_mismatch(_example) == "missing: b, c; extra (not parameters): d"


def test_mismatch_without_a_section_lists_every_parameter():
    def undocumented(self, x, y=0):
        """No section."""

    assert docstring_mismatch(undocumented) == "no Args: section; undocumented: x, y"


def test_mismatch_of_init_reads_the_class_docstring():
    class Documented:
        """A class.

        Parameters:
            x: one.
        """

        def __init__(self, x, *, y):
            """Build it.

            Args:
                y: two.
            """

    assert docstring_mismatch(Documented.__init__, Documented.__doc__) is None
    assert docstring_mismatch(Documented.__init__) == "missing: x"


def test_a_module_that_does_not_import_is_reported(monkeypatch):
    names = [PACKAGE, f"{PACKAGE}._missing"]
    monkeypatch.setattr(sys.modules[__name__], "module_names", lambda: names)
    modules = import_modules()
    assert modules[PACKAGE].__name__ == PACKAGE
    assert modules[f"{PACKAGE}._missing"].startswith("ModuleNotFoundError: ")
