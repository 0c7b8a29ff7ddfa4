"""Load a mission file: YAML -> profiles resolved -> validated ``MissionSpec``.

Every failure is a ``MissionError`` whose message is one line:
``<file>: <key path>: <what was expected> (got <value>)``.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from .airframe import AirframeSpec, LoadSpec
from .errors import format_validation_error
from .schema import MissionSpec
from .yaml_io import MissionError, read_mapping

PROFILE_KINDS = {"airframes": AirframeSpec, "loads": LoadSpec}
_PROFILE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,99}$")
_UNSAFE_NAME = re.compile(r"[/\\\x00-\x1f\x7f]")
# The profiles shipped with the project, used when the mission's folder has none.
DEFAULT_PROFILES_DIR = Path(__file__).resolve().parents[2] / "mission_configs" / "profiles"


def profiles_dir_for(mission_path: Path) -> Path:
    local = mission_path.parent / "profiles"
    return local if local.is_dir() else DEFAULT_PROFILES_DIR


def _deep_merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _deep_merge(out[key], value)
        else:
            out[key] = value
    return out


def _resolve_profile(value: Any, kind: str, where: str, mission_path: Path,
                     profiles_dir: Path) -> Any:
    """A profile name, or ``{profile: name, <overrides>}``, -> a validated spec."""
    if isinstance(value, str):
        name, overrides = value, {}
    elif isinstance(value, dict) and "profile" in value:
        name, overrides = value["profile"], {k: v for k, v in value.items() if k != "profile"}
    else:
        return value  # inline: validated with the mission
    if not isinstance(name, str) or not _PROFILE_NAME.match(name):
        raise MissionError(f"{mission_path}: {where}: expected a profile name "
                           f"(letters, digits, '-', '_', '.'), got {name!r}")
    path = profiles_dir / kind / f"{name}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in (profiles_dir / kind).glob("*.yaml"))
        raise MissionError(f"{mission_path}: {where}: no {kind[:-1]} profile {name!r} "
                           f"in {profiles_dir / kind} (known: {', '.join(known) or 'none'})")
    data = _deep_merge(read_mapping(path), overrides)
    model: type[BaseModel] = PROFILE_KINDS[kind]
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        source = path if not overrides else f"{path} (with overrides at {mission_path}: {where})"
        raise MissionError(format_validation_error(exc, source, model, data)) from None


def resolve_profiles(raw: dict[str, Any], mission_path: Path,
                     profiles_dir: Path | None = None) -> dict[str, Any]:
    """Replace profile references in ``raw`` by validated profile specs."""
    pdir = profiles_dir if profiles_dir is not None else profiles_dir_for(mission_path)
    data = dict(raw)
    vehicles = data.get("vehicles")
    if isinstance(vehicles, list):
        resolved = []
        for i, vehicle in enumerate(vehicles):
            if isinstance(vehicle, dict) and "airframe" in vehicle:
                vehicle = dict(vehicle)
                vehicle["airframe"] = _resolve_profile(vehicle["airframe"], "airframes",
                                                       f"vehicles[{i}].airframe",
                                                       mission_path, pdir)
            resolved.append(vehicle)
        data["vehicles"] = resolved
    if "load" in data and data["load"] is not None:
        data["load"] = _resolve_profile(data["load"], "loads", "load", mission_path, pdir)
    return data


def validate_mission(data: dict[str, Any], source: Path | str) -> MissionSpec:
    try:
        spec = MissionSpec.model_validate(data)
    except ValidationError as exc:
        raise MissionError(format_validation_error(exc, source, MissionSpec, data)) from None
    # The name becomes a directory (runs/<name>): no way out of it, nothing unprintable.
    if spec.name in (".", "..") or _UNSAFE_NAME.search(spec.name):
        raise MissionError(f"{source}: name: must be a plain name without path separators "
                           f"or control characters, got {spec.name!r}")
    return spec


def load_mission(path: str | Path, profiles_dir: Path | None = None) -> MissionSpec:
    """Parse and validate a mission file (raises MissionError, one line)."""
    path = Path(path)
    raw = read_mapping(path)
    data = resolve_profiles(raw, path, profiles_dir)
    data.setdefault("name", path.stem)
    return validate_mission(data, path)


def write_mission(spec: MissionSpec, path: Path) -> None:
    """The mission as flown (profiles resolved, overrides applied) as a mission file that
    ``load_mission`` reads back to an equal spec: a run's folder says what it ran."""
    import yaml

    text = yaml.safe_dump(spec.model_dump(mode="json"), sort_keys=False)
    path.write_text(f"# the mission as this run flew it (cooplift)\n{text}", encoding="utf-8")


def with_overrides(spec: MissionSpec, *, controller: str | None = None,
                   duration_s: float | None = None) -> MissionSpec:
    """The mission with command-line overrides applied, validated again."""
    data = spec.model_dump()
    if controller is not None:
        data["controller"]["kind"] = controller
    if duration_s is not None:
        data["duration_s"] = float(duration_s)
    return validate_mission(data, "command line")
