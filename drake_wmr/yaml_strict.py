"""Refuse YAML that pydrake would read differently from how it is written.

``yaml_load_typed`` keeps the last of two equal keys in a mapping without a
word, so a scenario that sets ``rho`` twice runs with whichever came last.
:func:`check_unique_keys` reads the text once more with PyYAML (which comes
with drake) and names the duplicate, its line and where it sits.
"""

from __future__ import annotations

from typing import Any

import yaml
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from drake_wmr.systems.validation import ConfigError

_MERGE_TAG = "tag:yaml.org,2002:merge"


def check_unique_keys(text: str, source: str) -> None:
    """Raise ConfigError if a mapping in ``text`` holds a key twice.

    Drake's tags (``!Tsmc {...}``, ``!IdealPlant {}``) are accepted whatever
    their name; merge keys (``<<: *base``) may be overridden, as YAML allows.

    Args:
        text: the YAML document, as read from the file.
        source: how the message names the document, e.g. ``"field.yaml"``.

    Raises:
        ConfigError: one line, either ``"<source> line 12: key 'rho' appears
            twice in controllers.TSMC (first at line 10)"`` or, if ``text`` is
            not YAML, ``"<source>: not valid YAML: <problem> at line N"``.
    """
    loader = _UniqueKeyLoader(text)
    try:
        loader.get_single_data()
    except _DuplicateKey as duplicate:
        raise ConfigError(f"{source} {duplicate}") from None
    except yaml.YAMLError as error:
        raise ConfigError(f"{source}: not valid YAML: {_describe(error)}") from None
    finally:
        loader.dispose()


class _DuplicateKey(Exception):
    """A key met twice in one mapping; the message lacks only the source."""


class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader whose mappings refuse a key they already hold."""

    def construct_document(self, node: Node) -> Any:
        # A mapping node does not know where it sits; map every node to its
        # dotted path once, before anything is constructed.
        self._paths = _node_paths(node)
        return super().construct_document(node)

    def construct_mapping(self, node: MappingNode, deep: bool = False) -> Any:
        first_lines: dict[str, int] = {}
        for key_node, _ in node.value:
            if not isinstance(key_node, ScalarNode) or key_node.tag == _MERGE_TAG:
                continue
            line = key_node.start_mark.line + 1
            if key_node.value in first_lines:
                path = self._paths.get(id(node), "")
                where = f"in {path}" if path else "at the top level"
                raise _DuplicateKey(
                    f"line {line}: key {key_node.value!r} appears twice {where}"
                    f" (first at line {first_lines[key_node.value]})"
                )
            first_lines[key_node.value] = line
        return super().construct_mapping(node, deep=deep)


def _construct_tagged(loader: _UniqueKeyLoader, suffix: str, node: Node) -> Any:
    """Build a node under an application tag (``!Tsmc``) as if untagged."""
    if isinstance(node, MappingNode):
        return loader.construct_mapping(node, deep=True)
    if isinstance(node, SequenceNode):
        return loader.construct_sequence(node, deep=True)
    return loader.construct_scalar(node)


_UniqueKeyLoader.add_multi_constructor("!", _construct_tagged)


def _node_paths(root: Node) -> dict[int, str]:
    """Map ``id(node)`` to its dotted path for ``root`` and every node below.

    Mapping entries are joined with ``.`` and list items indexed, e.g.
    ``controllers.TSMC`` or ``stages[1].gains``; the root's path is ``""``.
    A node reached again through an alias keeps the path of its anchor.
    """
    paths: dict[int, str] = {}
    pending = [(root, "")]
    while pending:
        node, path = pending.pop()
        if id(node) in paths:
            continue
        paths[id(node)] = path
        if isinstance(node, MappingNode):
            for key_node, value_node in reversed(node.value):
                key = key_node.value if isinstance(key_node, ScalarNode) else "?"
                pending.append((value_node, f"{path}.{key}" if path else key))
        elif isinstance(node, SequenceNode):
            for index in reversed(range(len(node.value))):
                pending.append((node.value[index], f"{path}[{index}]"))
    return paths


def _describe(error: yaml.YAMLError) -> str:
    """One line from a PyYAML error: its problem and the line it was found on."""
    problem = getattr(error, "problem", None) or str(error)
    mark = getattr(error, "problem_mark", None)
    text = " ".join(problem.split())
    return f"{text} at line {mark.line + 1}" if mark is not None else text
