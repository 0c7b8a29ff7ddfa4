"""PX4 flight modes: names <-> HEARTBEAT custom_mode and DO_SET_MODE parameters.

custom_mode = main_mode << 16 | sub_mode << 24 (PX4 ``px4_custom_mode.h``);
DO_SET_MODE takes param1 = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, param2 main, param3 sub.
"""

from __future__ import annotations

MAIN_MODES = {
    "MANUAL": 1, "ALTCTL": 2, "POSCTL": 3, "AUTO": 4, "ACRO": 5, "OFFBOARD": 6,
    "STABILIZED": 7, "RATTITUDE": 8, "TERMINATION": 10,
}
AUTO_SUB_MODES = {
    "READY": 1, "TAKEOFF": 2, "LOITER": 3, "MISSION": 4, "RTL": 5, "LAND": 6,
    "FOLLOW_TARGET": 8, "PRECLAND": 9, "VTOL_TAKEOFF": 10, "DESCEND": 20,
}
_MAIN_NAMES = {v: k for k, v in MAIN_MODES.items()}
_AUTO_NAMES = {v: k for k, v in AUTO_SUB_MODES.items()}
CUSTOM_MODE_ENABLED = 1


def mode_numbers(name: str) -> tuple[int, int]:
    """'OFFBOARD' -> (6, 0); 'AUTO.LAND' -> (4, 6). ValueError on an unknown name."""
    key = name.strip().upper()
    main_name, _, sub_name = key.partition(".")
    if main_name not in MAIN_MODES:
        raise ValueError(f"mode: unknown PX4 mode {name!r} (known: {', '.join(known_modes())})")
    main = MAIN_MODES[main_name]
    if main_name == "AUTO":
        if sub_name not in AUTO_SUB_MODES:
            raise ValueError(f"mode: {name!r} needs an AUTO sub mode, e.g. AUTO.LOITER")
        return main, AUTO_SUB_MODES[sub_name]
    if sub_name:
        raise ValueError(f"mode: {main_name} has no sub mode ({name!r})")
    return main, 0


def custom_mode(name: str) -> int:
    """The HEARTBEAT custom_mode of a mode name (OFFBOARD -> 393216)."""
    main, sub = mode_numbers(name)
    return main << 16 | sub << 24


def mode_name(custom: int) -> str:
    """HEARTBEAT custom_mode -> name; unknown values read 'UNKNOWN(0x...)'."""
    main = (custom >> 16) & 0xFF
    sub = (custom >> 24) & 0xFF
    name = _MAIN_NAMES.get(main)
    if name is None:
        return f"UNKNOWN(0x{custom:08x})"
    if name == "AUTO":
        sub_name = _AUTO_NAMES.get(sub)
        return f"AUTO.{sub_name}" if sub_name else f"AUTO.UNKNOWN({sub})"
    return name


def set_mode_params(name: str) -> tuple[float, float, float]:
    """param1..3 of MAV_CMD_DO_SET_MODE for a mode name."""
    main, sub = mode_numbers(name)
    return float(CUSTOM_MODE_ENABLED), float(main), float(sub)


def known_modes() -> list[str]:
    names = [m for m in MAIN_MODES if m != "AUTO"]
    return names + [f"AUTO.{s}" for s in AUTO_SUB_MODES]
