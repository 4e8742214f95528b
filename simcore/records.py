"""Aircraft records by name or inline: the built-in ones of ``simcore/data/aircraft`` and their kinds.

A record is the full 6-DoF kind (``kind = "six_dof"``, the default of a TOML without ``kind``,
e.g. ``cularis``) or the performance kind (:class:`~simcore.aircraft.performance.PerformanceRecord`).
:func:`flight_model` gives what a profile flies; the request resolves a name to its content, so
that the request hash covers it.
"""

from __future__ import annotations

from simcore.aircraft.model import Aircraft, load_aircraft
from simcore.aircraft.performance import PerformanceAircraft, PerformanceRecord, performance_aircraft
from simcore.data import available, load_record

SIX_DOF = "six_dof"
PERFORMANCE = "performance"


def builtin_names() -> list[str]:
    """Names of the built-in aircraft records."""
    return available("aircraft")


def builtin_kind(name: str) -> str:
    """``six_dof`` or ``performance`` for a built-in record."""
    return str(load_record("aircraft", name).get("kind", SIX_DOF))


def builtin_performance(name: str) -> PerformanceRecord:
    """A built-in performance record, validated."""
    return PerformanceRecord.model_validate(load_record("aircraft", name))


def record_kind(aircraft: str | PerformanceRecord) -> str:
    """The kind of ``design.aircraft`` (a built-in name or an inline record)."""
    return PERFORMANCE if isinstance(aircraft, PerformanceRecord) else builtin_kind(aircraft)


def performance_record(aircraft: str | PerformanceRecord) -> PerformanceRecord | None:
    """The performance record of ``design.aircraft``, None for a 6-DoF record."""
    if isinstance(aircraft, PerformanceRecord):
        return aircraft
    return builtin_performance(aircraft) if builtin_kind(aircraft) == PERFORMANCE else None


def flight_model(aircraft: str | PerformanceRecord) -> Aircraft | PerformanceAircraft:
    """What flies: the 6-DoF :class:`Aircraft` of a six_dof record, or a performance record's model."""
    record = performance_record(aircraft)
    return load_aircraft(aircraft) if record is None else performance_aircraft(record)
