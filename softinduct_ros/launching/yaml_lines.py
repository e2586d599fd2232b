"""A YAML safe loader whose mappings and sequences remember the line of every key and item."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

__all__ = ["LocatedList", "LocatedMap", "load_located"]


class LocatedMap(dict):
    """A dict with ``line`` (its first line) and ``key_lines`` (1-based line of each key)."""

    line: int = 0
    key_lines: dict[Any, int]

    def line_of(self, key: Any) -> int:
        """The line of ``key`` (of the mapping itself when the key is absent)."""
        return self.key_lines.get(key, self.line)


class LocatedList(list):
    """A list with ``line`` (its first line) and ``item_lines`` (1-based line of each item)."""

    line: int = 0
    item_lines: list[int]


class _LineLoader(yaml.SafeLoader):
    """SafeLoader building :class:`LocatedMap`/:class:`LocatedList` and refusing duplicate keys."""


def _construct_map(loader: _LineLoader, node: yaml.MappingNode) -> LocatedMap:
    loader.flatten_mapping(node)
    result = LocatedMap()
    result.line = node.start_mark.line + 1
    result.key_lines = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in result:
            raise yaml.constructor.ConstructorError(
                "while constructing a mapping", node.start_mark, f"found duplicate key {key!r}",
                key_node.start_mark)
        result[key] = loader.construct_object(value_node, deep=True)
        result.key_lines[key] = key_node.start_mark.line + 1
    return result


def _construct_list(loader: _LineLoader, node: yaml.SequenceNode) -> LocatedList:
    result = LocatedList(loader.construct_object(child, deep=True) for child in node.value)
    result.line = node.start_mark.line + 1
    result.item_lines = [child.start_mark.line + 1 for child in node.value]
    return result


_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_map)
_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_list)


def load_located(path: Path) -> Any:
    """Parse the YAML file ``path`` with line information.

    Raises:
        OSError: the file cannot be read.
        yaml.YAMLError: malformed YAML (its ``problem_mark`` has the line).
    """
    with path.open(encoding="utf-8") as handle:
        return yaml.load(handle, Loader=_LineLoader)  # a SafeLoader subclass
