"""Refuse YAML that pydrake would read differently from how it is written.

:func:`check_types` names the field where a value has the wrong kind (a
scalar for a list, ``true`` for a number), which pydrake's loader does not.

``yaml_load_typed`` keeps the last of two equal keys in a mapping without a
word, so a scenario that sets ``rho`` twice runs with whichever came last.
:func:`check_unique_keys` reads the text once more with PyYAML (which comes
with drake) and names the duplicate, its line and where it sits.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from typing import Any

import yaml
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from drake_wmr.limits import MAX_YAML_NODES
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
    check_depth(text, source)
    loader = None
    try:
        loader = _UniqueKeyLoader(text)  # refuses a NUL or control character
        loader.get_single_data()
    except (_DuplicateKey, _TooManyNodes) as problem:
        raise ConfigError(f"{source} {problem}") from None
    except yaml.YAMLError as error:
        raise ConfigError(
            f"{source}: not valid YAML: {_describe(error, text)}"
        ) from None
    except RecursionError:
        raise ConfigError(
            f"{source}: not valid YAML: values nest too deep to read"
        ) from None
    finally:
        if loader is not None:
            loader.dispose()


#: How deep mappings and lists may nest in a file (a scenario nests about 5).
MAX_DEPTH = 50


def check_depth(text: str, source: str) -> None:
    """Raise ConfigError if mappings and lists in ``text`` nest deeper than
    :data:`MAX_DEPTH`.

    PyYAML builds nodes recursively and Python's stack ends near 1000 levels
    (a ``RecursionError`` with no line); its scanner, used here, is not
    recursive, so the depth is found before anything is built.

    Args:
        text: the YAML document.
        source: how the message names the document.
    """
    depth = 0
    try:
        for token in yaml.scan(text, Loader=yaml.SafeLoader):
            if isinstance(token, _OPENS):
                depth += 1
                if depth > MAX_DEPTH:
                    line = token.start_mark.line + 1
                    raise ConfigError(
                        f"{source} line {line}: values nest more than {MAX_DEPTH} "
                        "deep (mappings and lists in one another)"
                    )
            elif isinstance(token, _CLOSES):
                depth -= 1
    except yaml.YAMLError as error:
        raise ConfigError(
            f"{source}: not valid YAML: {_describe(error, text)}"
        ) from None


_OPENS = (
    yaml.BlockMappingStartToken,
    yaml.BlockSequenceStartToken,
    yaml.FlowMappingStartToken,
    yaml.FlowSequenceStartToken,
)
_CLOSES = (yaml.BlockEndToken, yaml.FlowMappingEndToken, yaml.FlowSequenceEndToken)


class _DuplicateKey(Exception):
    """A key met twice in one mapping; the message lacks only the source."""


class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader whose mappings refuse a key they already hold."""

    def construct_document(self, node: Node) -> Any:
        # A mapping node does not know where it sits; map every node to its
        # dotted path once, before anything is constructed.
        self._paths = _node_paths(node)
        check_expanded_size(node, self._paths)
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


class _TooManyNodes(Exception):
    """Aliases expand a document past MAX_YAML_NODES; the message lacks the source."""


def check_expanded_size(root: Node, paths: dict[int, str] | None = None) -> None:
    """Raise if ``root`` holds more than :data:`~drake_wmr.limits.MAX_YAML_NODES`
    nodes with its aliases expanded (an alias bomb: ``&a [*b, *b, ...]``).

    Counted once per distinct node (aliases share their anchor's node), so
    the count costs the size of the text, not of the expansion.

    Args:
        root: the composed document.
        paths: ``id(node)`` -> dotted path (:func:`_node_paths`), to name where
            the expansion explodes; computed when not given.
    """
    sizes: dict[int, int] = {}
    open_nodes: set[int] = set()  # on the path from the root (a cycle's guard)
    pending = [(root, False)]
    while pending:  # post-order, without recursion
        node, children_done = pending.pop()
        if id(node) in sizes:
            continue
        children = _children(node)
        if not children_done:
            if id(node) in open_nodes:  # everything above it is below it
                where = (_node_paths(root) if paths is None else paths).get(id(node))
                raise _TooManyNodes(
                    f"line {node.start_mark.line + 1}: {where or 'the document'} "
                    "must not hold itself through an alias (*name): it would "
                    "expand without end"
                )
            open_nodes.add(id(node))
            pending.append((node, True))
            pending.extend(
                (child, False) for child in children if id(child) not in sizes
            )
            continue
        sizes[id(node)] = 1 + sum(sizes[id(child)] for child in children)
    total = sizes[id(root)]
    if total <= MAX_YAML_NODES:
        return
    # Name the smallest part that is too big alone: where the aliases explode.
    node = root
    while True:
        bigger = [c for c in _children(node) if sizes[id(c)] > MAX_YAML_NODES]
        if not bigger:
            break
        node = bigger[0]
    paths = _node_paths(root) if paths is None else paths
    where = paths.get(id(node)) or "the document"
    raise _TooManyNodes(
        f"line {node.start_mark.line + 1}: {where} must hold at most "
        f"{MAX_YAML_NODES:,} values with its aliases (*name) expanded, got "
        f"{sizes[id(node)]:.3g}; write the values out instead of nesting aliases"
    )


def _children(node: Node) -> list[Node]:
    if isinstance(node, MappingNode):
        return [item for pair in node.value for item in pair]
    if isinstance(node, SequenceNode):
        return list(node.value)
    return []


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


def _describe(error: yaml.YAMLError, text: str | None = None) -> str:
    """One line from a PyYAML error: its problem and the line it was found on
    (never the text around it, which may be a file that is not YAML)."""
    if isinstance(error, yaml.reader.ReaderError):
        where = f"at character {error.position}"
        if text is not None:  # the line and column of that character
            before = text[: error.position]
            column = error.position - (before.rfind("\n") + 1) + 1
            where = f"at line {before.count(chr(10)) + 1}, column {column}"
        return (
            f"character #x{error.character:04x} {where} is not allowed in YAML "
            "(special characters such as NUL are not)"
        )
    problem = getattr(error, "problem", None) or type(error).__name__
    mark = getattr(error, "problem_mark", None)
    text = " ".join(problem.split())
    return f"{text} at line {mark.line + 1}" if mark is not None else text


def check_types(text: str, source: str, schema: type, name: str = "scenario") -> None:
    """Raise ConfigError where ``text`` gives a value of the wrong kind for ``schema``.

    pydrake's loader turns a scalar where a list is meant, or ``true`` where
    a number is meant, into an error that names no field (or accepts it).
    This walks the YAML nodes beside the schema's type hints (dataclasses,
    Drake's config structs, ``Union`` chosen by tag, ``dict``, ``list``,
    ``float``, ``int``, ``bool``, ``str``, optional values) and names the
    dotted path, the value, the rule and the line. Keys the schema does not
    know are left to the loader, which refuses them.

    Args:
        text: the YAML document.
        source: how the message names the document.
        schema: the dataclass the document describes (e.g. ``Scenario``).
        name: the root's name in the dotted paths.
    """
    check_depth(text, source)
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as error:
        raise ConfigError(
            f"{source}: not valid YAML: {_describe(error, text)}"
        ) from None
    if root is None:
        raise ConfigError(
            f"{source} must hold a mapping of {name} keys, got an empty document"
        )
    if not isinstance(root, MappingNode):
        # Not a scenario at all (e.g. some other text file): say what it is,
        # not what it holds.
        kind = "a list" if isinstance(root, SequenceNode) else "a single value"
        raise ConfigError(f"{source} must hold a mapping of {name} keys, got {kind}")
    _check_node(root, schema, name, source)


def _fields(cls) -> dict:
    if dataclasses.is_dataclass(cls):
        hints = typing.get_type_hints(cls)
        return {f.name: hints[f.name] for f in dataclasses.fields(cls)}
    fields = getattr(cls, "__fields__", None)
    return {f.name: f.type for f in fields} if fields else {}


def _check_node(node: Node, schema, path: str, source: str) -> None:
    # A file names its line; a --set value is one line anyway.
    where = source if source == "--set" else f"{source} line {node.start_mark.line + 1}"

    def wrong(rule: str) -> None:
        value = node.value if isinstance(node, ScalarNode) else f"<{node.id}>"
        if len(value) > _MAX_SHOWN or "\n" in value:
            value = f"<a text of {len(value)} characters>"
        field = path.rsplit(".", 1)[-1]
        raise ConfigError(f"{where}: {path} must {rule}, got {field}={value}")

    origin, args = typing.get_origin(schema), typing.get_args(schema)
    if origin in (typing.Union, types.UnionType):
        options = [a for a in args if a is not type(None)]
        if type(None) in args and _is_null(node):
            return
        tag = node.tag[1:] if node.tag.startswith("!") and len(node.tag) > 1 else None
        if tag is not None:
            chosen = [a for a in options if _tag_name(a) == tag]
            if not chosen:
                tags = ", ".join(f"!{_tag_name(a)}" for a in options if _tag_name(a))
                field = path.rsplit(".", 1)[-1]
                raise ConfigError(
                    f"{where}: {path} must be tagged one of {tags}, got {field}="
                    f"!{tag if len(tag) <= _MAX_SHOWN else tag[:_MAX_SHOWN] + '...'}"
                )
            _check_node(node, chosen[0], path, source)
        elif len(options) == 1 or _fields(options[0]):
            _check_node(node, options[0], path, source)
        return
    if origin is dict:
        if not isinstance(node, MappingNode):
            wrong("be a mapping of names to entries")
        for key_node, value_node in node.value:
            _check_node(value_node, args[1], f"{path}.{key_node.value}", source)
        return
    if origin is list:
        if not isinstance(node, SequenceNode):
            wrong("be a list")
        for index, item in enumerate(node.value):
            _check_node(item, args[0], f"{path}[{index}]", source)
        return
    fields = _fields(schema)
    if fields:
        if not isinstance(node, MappingNode):
            wrong(f"be a mapping of the fields of {schema.__name__}")
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, ScalarNode) else None
            if key in fields:
                _check_node(value_node, fields[key], f"{path}.{key}", source)
            elif key_node.tag != _MERGE_TAG:
                _unknown_key(key, key_node, path, fields, source)
        return
    if schema in (float, int, bool, str):
        if not isinstance(node, ScalarNode):
            wrong(
                f"be a single {'number' if schema in (float, int) else schema.__name__}"
            )
        kind = node.tag.rsplit(":", 1)[-1]
        if kind == "str" and node.style is None and _is_number(node.value):
            kind = "float"  # YAML 1.1 reads 1e-3 as text; Drake reads a number
        if schema in (float, int) and kind not in ("int", "float"):
            wrong("be a number")
        if schema is int and kind != "int":
            wrong("be a whole number")
        if schema is bool and kind != "bool":
            wrong("be true or false")


#: The longest value or key an error shows as written; a longer one (or one of
#: several lines) is described by its length, so no file is echoed whole.
_MAX_SHOWN = 60


def _unknown_key(key, key_node: Node, path: str, fields: dict, source: str) -> None:
    """Raise ConfigError for a key ``path`` has no field for; the key is shown
    only when it looks like a field name (a file that is not a scenario has
    keys that are its contents)."""
    where = (
        source if source == "--set" else f"{source} line {key_node.start_mark.line + 1}"
    )
    looks_like_a_name = (
        isinstance(key, str)
        and 0 < len(key) <= _MAX_SHOWN
        and all(c.isalnum() or c in "_-+." for c in key)
    )
    what = f"no field {key!r}" if looks_like_a_name else "a key that is not a field"
    raise ConfigError(
        f"{where}: {path} has {what} (its fields: {', '.join(sorted(fields))})"
    )


def _tag_name(cls) -> str:
    """The YAML tag of ``cls`` without its "!": its name, as pydrake writes it
    (a template instance such as ``UniformVector𝓣None𝓤`` is ``UniformVector``)."""
    return getattr(cls, "__name__", "").split("𝓣")[0]


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _is_null(node: Node) -> bool:
    return isinstance(node, ScalarNode) and node.tag.endswith(":null")


def check_value_types(text: str, source: str, schema, path: str) -> None:
    """:func:`check_types` for one value (YAML ``text``) of type ``schema`` at ``path``.

    Args:
        text: the value as YAML (``[1, 1, 0.5]``, ``!IdealPlant {}``).
        source: how the message names it (``--set``).
        schema: the value's type.
        path: its dotted path in the scenario.
    """
    try:
        node = yaml.compose(f"value: {text}\n", Loader=yaml.SafeLoader)
    except yaml.YAMLError as error:
        raise ConfigError(
            f"{source} {path}: not valid YAML: {_describe(error)}"
        ) from None
    try:  # paths below the wrapper's "value" named from ``path``
        paths = {k: path + v[5:] for k, v in _node_paths(node).items()}
        check_expanded_size(node, paths)
    except _TooManyNodes as problem:
        raise ConfigError(f"{source} {path}: {problem}") from None
    _check_node(node.value[0][1], schema, path, source)
