"""Reading YAML safely: safe types only, no aliases, no duplicate keys, bounded size.

Aliases are refused outright (an anchor/alias "billion laughs" expands
exponentially, and a mission has no use for them); a duplicate key would
silently drop a value, so it is an error too. ``1e-3`` reads as a float (YAML
1.1 would make it a string).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml
from yaml.constructor import ConstructorError
from yaml.events import AliasEvent
from yaml.nodes import MappingNode

MAX_FILE_BYTES = 1_000_000
# A mission has a few hundred YAML nodes; pure-Python parsing costs ~60 us and ~1 kB
# per node, so a 1 MB flow list (300k nodes) would take 20 s and 300 MB: stop early.
MAX_NODES = 10_000
# A message quotes the offending key; a hostile one must not flood the terminal.
MAX_MESSAGE_CHARS = 1000
_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f]")


def _one_line(text: str) -> str:
    """Whitespace collapsed, control characters (terminal escapes) and lone surrogates
    escaped, length capped: safe to print whatever the file contained."""
    text = " ".join(text.split())
    text = _CONTROL.sub(lambda m: f"\\x{ord(m.group()):02x}", text)
    text = text.encode("utf-8", "backslashreplace").decode("utf-8")
    if len(text) > MAX_MESSAGE_CHARS:
        half = (MAX_MESSAGE_CHARS - 5) // 2
        text = f"{text[:half]} ... {text[-half:]}"
    return text


class MissionError(ValueError):
    """An invalid mission or profile; ``str()`` is one line naming file and key."""

    def __init__(self, message: object) -> None:
        super().__init__(_one_line(str(message)))


class _StrictLoader(yaml.SafeLoader):
    _nodes = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        self._nodes += 1
        if self._nodes > MAX_NODES:
            mark = self.peek_event().start_mark
            raise yaml.YAMLError(f"line {mark.line + 1}: more than {MAX_NODES} YAML values; "
                                 "a mission has a few hundred")
        if self.check_event(AliasEvent):
            event = self.peek_event()
            mark = event.start_mark
            raise yaml.YAMLError(f"line {mark.line + 1}: YAML aliases (*{event.anchor}) "
                                 "are not allowed in a mission")
        return super().compose_node(parent, index)

    def construct_mapping(self, node: MappingNode, deep: bool = False) -> dict:
        seen: set = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            try:
                if key in seen:
                    raise ConstructorError(None, None, f"duplicate key {key!r}",
                                           key_node.start_mark)
            except TypeError:
                raise ConstructorError(None, None, "unhashable key",
                                       key_node.start_mark) from None
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


# YAML 1.2 floats (1e-3, 1E6): PyYAML's 1.1 resolver wants a dot in the mantissa.
_StrictLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                  |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                  |\.[0-9_]+(?:[eE][-+][0-9]+)?
                  |[-+]?\.(?:inf|Inf|INF)
                  |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."),
)


def _describe_yaml_error(exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None)
    if mark is not None and problem:
        return f"line {mark.line + 1}, column {mark.column + 1}: YAML error: {problem}"
    return " ".join(str(exc).split())


def read_mapping(path: Path) -> dict[str, Any]:
    """The top-level mapping of a YAML file, or MissionError naming the file."""
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise MissionError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if not path.is_file():
        raise MissionError(f"{path}: not a file")
    if size > MAX_FILE_BYTES:
        raise MissionError(f"{path}: file too large ({size} bytes, limit {MAX_FILE_BYTES})")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise MissionError(f"{path}: cannot read: {exc}") from None
    try:
        data = yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as exc:
        raise MissionError(f"{path}: {_describe_yaml_error(exc)}") from None
    except RecursionError:
        raise MissionError(f"{path}: YAML nesting too deep") from None
    if not isinstance(data, dict):
        kind = "empty" if data is None else f"a {type(data).__name__}"
        raise MissionError(f"{path}: top level must be a mapping of sections, got {kind}")
    bad = [k for k in data if not isinstance(k, str)]
    if bad:
        raise MissionError(f"{path}: top-level keys must be strings, got {bad[0]!r}")
    return data
