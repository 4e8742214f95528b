"""Battery packs of an aircraft record: a generic pack of a chemistry, or Tremblay parameters given.

docs/model.md §5. A generic pack scales a representative cell's Tremblay parameters to the pack:
``series`` = round(nominal voltage / the cell's nominal voltage) cells in series multiply the
voltage terms (E₀, K, A, R_b, V_max) and divide the charger's CV gains, so that each cell sees the
study's charger; the capacity Q = energy / nominal voltage then scales the string as parallel
strings do (:meth:`~simcore.battery.BatteryParams.for_capacity`).

The representative Li-ion (NMC/NCA, and LiPo, whose discharge curve is alike) cell is one cell of
the study's 3S pack (``simcore/data/battery/li_ion_3s.toml``): the generic ``li-ion`` pack of
35.46 Wh at 11.1 V *is* that pack. The representative LiFePO₄ cell *(ours)* is
:func:`fit_tremblay` of :data:`LIFEPO4_POINTS`, the typical points of a 2.5 Ah 26650 LiFePO₄
cell's 0.2 C discharge curve (its flat plateau near 3.2–3.3 V, 3.6 V charge limit), with the
study's charger gains per cell.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from functools import cache
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator
from pydantic_core import PydanticCustomError

from simcore.battery import BatteryParams, load_battery
from simcore.data import DATA_DIR

#: Cells of the study's reference pack, and their nominal voltage [V].
_REFERENCE_SERIES = 3
CELL_NOMINAL_V = {"li-ion": 3.7, "lipo": 3.7, "lifepo4": 3.2}


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class GenericPack(_Spec):
    """A pack of a chemistry given by its energy and nominal voltage."""

    chemistry: Literal["li-ion", "lipo", "lifepo4"] = Field(description="li-ion (NMC/NCA), lipo or lifepo4")
    energy_wh: float = Field(gt=0.0, le=100_000.0, description="nominal energy [Wh]")
    nominal_voltage_v: float = Field(gt=0.0, le=1000.0, description="nominal pack voltage [V]")


class TremblayParams(_Spec):
    """The model's own parameters (docs/model.md §5); charger and filter default to the study's."""

    capacity_ah: float = Field(gt=0.0, le=10_000.0)
    e0_v: float = Field(gt=0.0)
    k_v_per_ah: float = Field(ge=0.0)
    a_v: float = Field(ge=0.0)
    b_per_ah: float = Field(gt=0.0)
    r_ohm: float = Field(ge=0.0)
    v_max_v: float = Field(gt=0.0)
    eta_charge: float = Field(0.95, gt=0.0, le=1.0)
    t_filter_s: float = Field(30.0, ge=0.0)
    ageing: float = Field(1.0, gt=0.0, le=1.0)
    kp_a_per_v: float = Field(16.0, ge=0.0)
    ki_a_per_vs: float = Field(0.6, ge=0.0)


class TremblayPack(_Spec):
    tremblay: TremblayParams


class CellPack(_Spec):
    """``series`` × ``parallel`` cells of the built-in library (``simcore/data/battery/cells.toml``)."""

    cell: str = Field(description="a cell of the built-in library")
    series: int = Field(ge=1, le=400)
    parallel: int = Field(1, ge=1, le=400)

    @field_validator("cell")
    @classmethod
    def _known_cell(cls, value: str) -> str:
        known = sorted(cell_library())
        if value not in known:
            raise PydanticCustomError("value_error", f"unknown cell {value!r}; allowed: {', '.join(known)}")
        return value


BatterySpec = GenericPack | CellPack | TremblayPack


@cache
def cell_library() -> dict[str, dict[str, Any]]:
    """The built-in cells by name, as their datasheet values."""
    with (DATA_DIR / "battery" / "cells.toml").open("rb") as fh:
        return tomllib.load(fh)


class DatasheetPoints(_Spec):
    """What a cell's datasheet gives for the fit of Tremblay & Dessaint (2009), at one discharge current.

    Points of the constant-current discharge curve: fully charged, end of the exponential zone,
    end of the nominal zone; the rated capacity, internal resistance and that current.
    """

    full_voltage_v: float = Field(gt=0.0, description="V_full, fully charged")
    exponential_voltage_v: float = Field(gt=0.0, description="V_exp, end of the exponential zone")
    exponential_capacity_ah: float = Field(gt=0.0, description="Q_exp, charge drawn at V_exp")
    nominal_voltage_v: float = Field(gt=0.0, description="V_nom, end of the nominal zone")
    nominal_capacity_ah: float = Field(gt=0.0, description="Q_nom, charge drawn at V_nom")
    capacity_ah: float = Field(gt=0.0, description="Q, maximum capacity")
    r_ohm: float = Field(ge=0.0, description="internal resistance")
    current_a: float = Field(gt=0.0, description="discharge current of the curve")
    charge_voltage_v: float | None = Field(None, gt=0.0, description="CV charge limit; default V_full")

    @model_validator(mode="after")
    def _ordered(self) -> DatasheetPoints:
        if not self.full_voltage_v > self.exponential_voltage_v > self.nominal_voltage_v:
            raise PydanticCustomError("value_error", "need full_voltage_v > exponential_voltage_v > nominal_voltage_v")
        if not self.exponential_capacity_ah < self.nominal_capacity_ah < self.capacity_ah:
            raise PydanticCustomError("value_error", "need exponential_capacity_ah < nominal_capacity_ah < capacity_ah")
        return self


#: Typical 0.2 C discharge points of a 2.5 Ah 26650 LiFePO₄ cell *(ours, representative)*.
LIFEPO4_POINTS = {
    "full_voltage_v": 3.45,
    "exponential_voltage_v": 3.32,
    "exponential_capacity_ah": 0.125,
    "nominal_voltage_v": 3.2,
    "nominal_capacity_ah": 2.25,
    "capacity_ah": 2.5,
    "r_ohm": 0.008,
    "current_a": 0.5,
    "charge_voltage_v": 3.6,
}


def fit_tremblay(points: DatasheetPoints) -> TremblayParams:
    """Tremblay parameters from datasheet points (Tremblay & Dessaint 2009, §3; docs/model.md §5).

    A = V_full − V_exp;  B = 3 / Q_exp (the exponential term has decayed to e⁻³ at Q_exp);
    K = (V_full − V_nom + A (e^(−B Q_nom) − 1)) (Q − Q_nom) / Q_nom;
    E₀ = V_full + K + R i − A.
    """
    a_v = points.full_voltage_v - points.exponential_voltage_v
    b_per_ah = 3.0 / points.exponential_capacity_ah
    q, q_nom = points.capacity_ah, points.nominal_capacity_ah
    k_v_per_ah = (
        (points.full_voltage_v - points.nominal_voltage_v + a_v * (math.exp(-b_per_ah * q_nom) - 1.0))
        * (q - q_nom)
        / q_nom
    )
    e0_v = points.full_voltage_v + k_v_per_ah + points.r_ohm * points.current_a - a_v
    return TremblayParams(
        capacity_ah=q,
        e0_v=e0_v,
        k_v_per_ah=k_v_per_ah,
        a_v=a_v,
        b_per_ah=b_per_ah,
        r_ohm=points.r_ohm,
        v_max_v=points.charge_voltage_v or points.full_voltage_v,
    )


def cell_pack(spec: CellPack) -> BatteryParams:
    """``series`` × ``parallel`` library cells: the generic Li-ion curve at the cell's capacity and voltage,
    with the cell's datasheet resistance and charge voltage (``cells.toml``)."""
    cell = cell_library()[spec.cell]
    one = generic_pack(GenericPack(chemistry="li-ion", energy_wh=cell["capacity_ah"] * 3.7, nominal_voltage_v=3.7))
    ratio = cell["nominal_voltage_v"] / CELL_NOMINAL_V["li-ion"]
    string = dataclasses.replace(
        one,
        e0_v=one.e0_v * ratio * spec.series,
        k_v_per_ah=one.k_v_per_ah * ratio * spec.series,
        a_v=one.a_v * ratio * spec.series,
        r_ohm=cell["r_ohm"] * spec.series,
        v_max_v=cell["charge_voltage_v"] * spec.series,
        kp_a_per_v=one.kp_a_per_v / spec.series,
        ki_a_per_vs=one.ki_a_per_vs / spec.series,
    )
    return string.scaled(spec.parallel)


def series_cells(chemistry: str, nominal_voltage_v: float) -> int:
    """Cells in series of a generic pack: the nominal voltage over the cell's, rounded (at least 1)."""
    return max(1, round(nominal_voltage_v / CELL_NOMINAL_V[chemistry]))


def _reference_string(chemistry: str) -> tuple[BatteryParams, int]:
    """The representative string of a chemistry and its cells in series (module docstring)."""
    if chemistry == "lifepo4":
        study = load_battery()
        cell = BatteryParams(**fit_tremblay(DatasheetPoints(**LIFEPO4_POINTS)).model_dump())
        per_cell = _REFERENCE_SERIES  # the study's string gains [A/V] for one of its cells
        gains = {"kp_a_per_v": study.kp_a_per_v * per_cell, "ki_a_per_vs": study.ki_a_per_vs * per_cell}
        return dataclasses.replace(cell, **gains), 1
    return load_battery(), _REFERENCE_SERIES


def generic_pack(spec: GenericPack) -> BatteryParams:
    """The Tremblay parameters of a generic pack (module docstring)."""
    reference, reference_series = _reference_string(spec.chemistry)
    ratio = series_cells(spec.chemistry, spec.nominal_voltage_v) / reference_series
    string = dataclasses.replace(
        reference,
        e0_v=reference.e0_v * ratio,
        k_v_per_ah=reference.k_v_per_ah * ratio,
        a_v=reference.a_v * ratio,
        r_ohm=reference.r_ohm * ratio,
        v_max_v=reference.v_max_v * ratio,
        kp_a_per_v=reference.kp_a_per_v / ratio,
        ki_a_per_vs=reference.ki_a_per_vs / ratio,
    )
    return string.for_capacity(spec.energy_wh / spec.nominal_voltage_v)


def pack_params(spec: BatterySpec) -> BatteryParams:
    """The :class:`~simcore.battery.BatteryParams` of a record's ``battery`` block."""
    if isinstance(spec, TremblayPack):
        return BatteryParams(**spec.tremblay.model_dump())
    if isinstance(spec, CellPack):
        return cell_pack(spec)
    return generic_pack(spec)
