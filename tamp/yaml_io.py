"""YAML loading where only true/false are booleans, so `on: table` means a support, and a key given
twice in one mapping is an error (YAML's default keeps the last one silently)."""

from __future__ import annotations

import re
from typing import Any

import yaml
from yaml.constructor import ConstructorError


_Base = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # the C parser is ~5x faster


class _Loader(_Base):
    def construct_mapping(self, node, deep=False):
        # refuse duplicate keys: `milk: {on: fridge}` twice would otherwise keep only the last
        if isinstance(node, yaml.MappingNode):
            seen: dict[Any, Any] = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    hash(key)
                except TypeError:
                    continue      # the base constructor reports unhashable keys itself
                if key in seen:
                    raise ConstructorError(
                        "while reading a mapping", node.start_mark,
                        f"duplicate key {key!r} (first at line {seen[key].line + 1}); give each key once",
                        key_node.start_mark)
                seen[key] = key_node.start_mark
        return super().construct_mapping(node, deep=deep)


# YAML 1.1 reads on/off/yes/no as booleans; scene files use `on:` as a relation.
_Loader.yaml_implicit_resolvers = {
    k: [(tag, rx) for tag, rx in v if tag != "tag:yaml.org,2002:bool"]
    for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF"))


def yaml_problem(e: Exception) -> str:
    """A YAML error as one line with its place: 'line 31, column 3: duplicate key ... (while reading a
    mapping at line 5)' (without PyYAML's '<unicode string>' and its excerpt of the file)."""
    if isinstance(e, yaml.MarkedYAMLError) and e.problem_mark is not None:
        m = e.problem_mark
        out = f"line {m.line + 1}, column {m.column + 1}: {e.problem}"
        if e.context:
            at = f" at line {e.context_mark.line + 1}" if e.context_mark is not None else ""
            out += f" ({e.context}{at})"
        return " ".join(out.split())
    return " ".join(str(e).replace(' in "<unicode string>"', "").split())


def load_yaml(text: str) -> Any:
    """Parse YAML text with the relation-friendly boolean rules; duplicate keys raise a YAMLError."""
    return yaml.load(text, Loader=_Loader)
