"""Every public system is documented: a docstring, and a place in docs/systems.md."""

import os

import pytest

import drake_wmr.systems as systems

DOCS = os.path.join(os.path.dirname(os.path.dirname(__file__)), "docs", "systems.md")


@pytest.mark.parametrize("name", systems.__all__)
def test_public_name_has_docstring_and_docs_entry(name):
    obj = getattr(systems, name)
    assert obj.__doc__ and len(obj.__doc__.strip()) > 20, name
    with open(DOCS, encoding="utf-8") as handle:
        assert f"`{name}" in handle.read(), f"{name} missing from docs/systems.md"
