"""PX4 flight modes as they appear on MAVLink (``px4_custom_mode.h``).

``custom_mode = main_mode << 16 | sub_mode << 24``; ``base_mode`` flags as PX4
v1.16 SITL reported them (``px4-sitl-1.16-behaviour.md``): AUTO modes 0x1D
(0x9D armed), POSCTL 0x51 (0xD1 armed), OFFBOARD 0x01 (0x81 armed).
"""

from __future__ import annotations

from enum import Enum

# MAV_MODE_FLAG bits
FLAG_CUSTOM_MODE_ENABLED = 1
FLAG_AUTO = 4
FLAG_GUIDED = 8
FLAG_STABILIZE = 16
FLAG_MANUAL_INPUT = 64
FLAG_SAFETY_ARMED = 128

MAIN_MANUAL, MAIN_ALTCTL, MAIN_POSCTL, MAIN_AUTO, MAIN_ACRO = 1, 2, 3, 4, 5
MAIN_OFFBOARD, MAIN_STABILIZED, MAIN_TERMINATION = 6, 7, 10
SUB_TAKEOFF, SUB_LOITER, SUB_MISSION, SUB_RTL, SUB_LAND, SUB_DESCEND = 2, 3, 4, 5, 6, 20


class Mode(Enum):
    """The modes the emulator knows, valued (main_mode, sub_mode)."""

    MANUAL = (MAIN_MANUAL, 0)
    ALTCTL = (MAIN_ALTCTL, 0)
    POSCTL = (MAIN_POSCTL, 0)
    ACRO = (MAIN_ACRO, 0)
    OFFBOARD = (MAIN_OFFBOARD, 0)
    STABILIZED = (MAIN_STABILIZED, 0)
    TERMINATION = (MAIN_TERMINATION, 0)
    AUTO_TAKEOFF = (MAIN_AUTO, SUB_TAKEOFF)
    AUTO_LOITER = (MAIN_AUTO, SUB_LOITER)
    AUTO_MISSION = (MAIN_AUTO, SUB_MISSION)
    AUTO_RTL = (MAIN_AUTO, SUB_RTL)
    AUTO_LAND = (MAIN_AUTO, SUB_LAND)
    AUTO_DESCEND = (MAIN_AUTO, SUB_DESCEND)

    @property
    def custom_mode(self) -> int:
        main, sub = self.value
        return (main << 16) | (sub << 24)

    @property
    def is_auto(self) -> bool:
        return self.value[0] == MAIN_AUTO

    @property
    def is_manual_family(self) -> bool:
        """Modes flown from sticks (none are connected in the emulator)."""
        return self.value[0] in (MAIN_MANUAL, MAIN_ALTCTL, MAIN_POSCTL, MAIN_ACRO, MAIN_STABILIZED)

    def base_mode(self, armed: bool) -> int:
        flags = FLAG_CUSTOM_MODE_ENABLED
        if self.is_auto:
            flags |= FLAG_AUTO | FLAG_GUIDED | FLAG_STABILIZE
        elif self in (Mode.POSCTL, Mode.ALTCTL, Mode.STABILIZED):
            flags |= FLAG_MANUAL_INPUT | FLAG_STABILIZE
        elif self in (Mode.MANUAL, Mode.ACRO):
            flags |= FLAG_MANUAL_INPUT
        if armed:
            flags |= FLAG_SAFETY_ARMED
        return flags


_BY_VALUE = {m.value: m for m in Mode}
# PX4 treats an AUTO request with sub mode 0 as AUTO.LOITER's neighbour MISSION; the
# emulator flies no missions, so it maps it to LOITER (documented in docs/bridge.md).
_BY_VALUE[(MAIN_AUTO, 0)] = Mode.AUTO_LOITER


def mode_from_request(main_mode: float, sub_mode: float) -> Mode | None:
    """The mode DO_SET_MODE asks for (param2, param3), or None if PX4 has no such mode."""
    try:
        main, sub = int(main_mode), int(sub_mode)
    except (ValueError, OverflowError):
        return None
    if main != MAIN_AUTO:
        sub = 0
    return _BY_VALUE.get((main, sub))


def mode_from_custom(custom_mode: int) -> Mode | None:
    return _BY_VALUE.get(((custom_mode >> 16) & 0xFF, (custom_mode >> 24) & 0xFF))
