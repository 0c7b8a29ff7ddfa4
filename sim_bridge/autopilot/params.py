"""The emulated autopilot's parameters: a small real subset of PX4's, each of
which changes behaviour when set (or is stored and reported, as listed in
``docs/bridge.md``).

PARAM_VALUE carries INT32 parameters byte-wise in the float field
(``PARAM_ENCODE_BYTEWISE``), as PX4 does: MAV_SYS_ID = 1 arrives as 1.4e-45.
"""

from __future__ import annotations

import struct
import zlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from .mavlink_io import mavlink
from .rate_loop import RateLoopParams

PARAM_TYPE_UINT32 = mavlink.MAV_PARAM_TYPE_UINT32
PARAM_TYPE_INT32 = mavlink.MAV_PARAM_TYPE_INT32
PARAM_TYPE_REAL32 = mavlink.MAV_PARAM_TYPE_REAL32
HASH_CHECK_NAME = "_HASH_CHECK"
HASH_CHECK_INDEX = 65535


@dataclass(frozen=True)
class ParamDef:
    name: str
    ptype: int
    default: float
    minimum: float
    maximum: float


def _r(name: str, default: float, lo: float = 0.0, hi: float = 1e6) -> ParamDef:
    return ParamDef(name, PARAM_TYPE_REAL32, default, lo, hi)


def _i(name: str, default: int, lo: int, hi: int) -> ParamDef:
    return ParamDef(name, PARAM_TYPE_INT32, float(default), float(lo), float(hi))


def default_definitions() -> tuple[ParamDef, ...]:
    """PX4 v1.16 names and defaults (SIH values where PX4 SITL reported them)."""
    rate = RateLoopParams()
    rate_defs = tuple(_r(name, getattr(rate, name.lower())) for name in RateLoopParams.px4_names()
                      if name != "THR_MDL_FAC")
    return (
        _i("MAV_SYS_ID", 1, 1, 250),
        _r("COM_OF_LOSS_T", 1.0, 0.0, 60.0),
        _i("COM_OBL_RC_ACT", 0, 0, 7),
        _i("NAV_RCL_ACT", 2, 0, 6),
        _r("COM_FAIL_ACT_T", 5.0, 0.0, 25.0),
        _r("COM_DISARM_LAND", 2.0, -1.0, 20.0),
        _r("COM_DISARM_PRFLT", 10.0, -1.0, 20.0),
        _r("COM_SPOOLUP_TIME", 1.0, 0.0, 30.0),
        _i("NAV_DLL_ACT", 0, 0, 6),
        _i("COM_DL_LOSS_T", 10, 5, 300),
        _i("COM_RC_IN_MODE", 1, 0, 4),
        _i("COM_RCL_EXCEPT", 0, 0, 31),
        _r("SIH_MASS", 1.0, 0.0, 1e4),
        _r("SIH_T_MAX", 5.0, 0.0, 1e4),
        _r("RTL_RETURN_ALT", 30.0, 0.0, 1500.0),
        _r("MPC_LAND_SPEED", 0.7, 0.3, 4.0),
        _r("MPC_THR_HOVER", 0.5, 0.1, 0.8),
        _r("MPC_THR_MIN", 0.12, 0.05, 0.5),
        _r("THR_MDL_FAC", rate.thr_mdl_fac, 0.0, 1.0),
        *rate_defs,
    )


def float_to_wire(value: float, ptype: int) -> float:
    """The float that carries ``value`` in PARAM_VALUE/PARAM_SET (byte-wise for ints)."""
    if ptype == PARAM_TYPE_REAL32:
        return float(value)
    fmt = "<i" if ptype == PARAM_TYPE_INT32 else "<I"
    return struct.unpack("<f", struct.pack(fmt, int(value)))[0]


def wire_to_value(wire: float, ptype: int) -> float:
    if ptype == PARAM_TYPE_REAL32:
        return float(wire)
    fmt = "<i" if ptype == PARAM_TYPE_INT32 else "<I"
    return float(struct.unpack(fmt, struct.pack("<f", wire))[0])


class ParamStore:
    """Values by name, in a fixed index order; ``on_change(name, value)`` after a set.

    ``on_change`` may raise ValueError to refuse a value (the old one is kept).
    """

    def __init__(self, defs: tuple[ParamDef, ...], overrides: Mapping[str, float] | None = None,
                 on_change: Callable[[str, float], None] | None = None) -> None:
        self._defs = {d.name: d for d in defs}
        self._order = [d.name for d in defs]
        self._values = {d.name: d.default for d in defs}
        for name, value in (overrides or {}).items():
            if name not in self._defs:
                raise ValueError(f"params.{name}: not a parameter of the emulated autopilot")
            self._values[name] = self._checked(name, float(value))
        self.on_change = on_change

    def __getitem__(self, name: str) -> float:
        return self._values[name]

    def __contains__(self, name: str) -> bool:
        return name in self._defs

    @property
    def count(self) -> int:
        return len(self._order)

    def names(self) -> list[str]:
        return list(self._order)

    def index(self, name: str) -> int:
        return self._order.index(name)

    def name_at(self, index: int) -> str | None:
        return self._order[index] if 0 <= index < len(self._order) else None

    def ptype(self, name: str) -> int:
        return self._defs[name].ptype

    def _checked(self, name: str, value: float) -> float:
        d = self._defs[name]
        if not (d.minimum <= value <= d.maximum):
            raise ValueError(f"{name}: {value} outside [{d.minimum}, {d.maximum}]")
        if d.ptype != PARAM_TYPE_REAL32:
            value = float(int(value))
        return value

    def set(self, name: str, value: float) -> bool:
        """Set a value; False (value kept) if it is out of range or refused."""
        try:
            value = self._checked(name, value)
            old = self._values[name]
            self._values[name] = value
            if self.on_change is not None and value != old:
                try:
                    self.on_change(name, value)
                except ValueError:
                    self._values[name] = old
                    raise
        except ValueError:
            return False
        return True

    def hash_check(self) -> int:
        """A 32-bit digest of names and values (PX4's _HASH_CHECK lets clients cache)."""
        crc = 0
        for name in self._order:
            crc = zlib.crc32(name.encode(), crc)
            crc = zlib.crc32(struct.pack("<f", float_to_wire(self._values[name],
                                                             self.ptype(name))), crc)
        return crc & 0xFFFFFFFF

    def value_message(self, name: str) -> mavlink.MAVLink_param_value_message:
        if name == HASH_CHECK_NAME:
            return mavlink.MAVLink_param_value_message(
                HASH_CHECK_NAME.encode(), float_to_wire(self.hash_check(), PARAM_TYPE_UINT32),
                PARAM_TYPE_UINT32, self.count, HASH_CHECK_INDEX)
        ptype = self.ptype(name)
        return mavlink.MAVLink_param_value_message(
            name.encode(), float_to_wire(self._values[name], ptype), ptype, self.count,
            self.index(name))
