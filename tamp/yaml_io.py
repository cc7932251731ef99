"""YAML loading where only true/false are booleans, so `on: table` means a support."""

from __future__ import annotations

import re
from typing import Any

import yaml


_Base = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # the C parser is ~5x faster


class _Loader(_Base):
    pass


# YAML 1.1 reads on/off/yes/no as booleans; scene files use `on:` as a relation.
_Loader.yaml_implicit_resolvers = {
    k: [(tag, rx) for tag, rx in v if tag != "tag:yaml.org,2002:bool"]
    for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF"))


def load_yaml(text: str) -> Any:
    """Parse YAML text with the relation-friendly boolean rules."""
    return yaml.load(text, Loader=_Loader)
