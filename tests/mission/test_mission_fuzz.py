"""Whatever a mission file holds, loading it ends in a MissionSpec or one MissionError
line (never another exception, never a multi-line message)."""

from __future__ import annotations

import tempfile
from pathlib import Path

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gcs.mission import MissionError, load_mission

ROOT = Path(__file__).resolve().parents[2]
BASE = yaml.safe_load((ROOT / "mission_configs" / "paper-circle.yaml").read_text())

scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**30, 10**30),
                    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=20))
values = st.recursive(scalars, lambda kids: st.one_of(
    st.lists(kids, max_size=4), st.dictionaries(st.text(max_size=8), kids, max_size=4)),
    max_leaves=12)


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


PATHS = [p for p in _paths(BASE) if p]


def _set(data, path, value):
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value


def _load(text: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "m.yaml"
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        try:
            load_mission(path)
        except MissionError as exc:
            assert "\n" not in str(exc)
            assert str(path) in str(exc) or "profiles" in str(exc)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(PATHS), values)
def test_replacing_any_value_is_handled(path, value) -> None:
    data = yaml.safe_load(yaml.safe_dump(BASE))
    _set(data, path, value)
    _load(yaml.safe_dump(data, allow_unicode=True))


@settings(max_examples=80, deadline=None)
@given(st.text(max_size=300))
def test_arbitrary_text_is_handled(text) -> None:
    _load(text)
