"""Battery packs of an aircraft record: a generic pack of a chemistry, or Tremblay parameters given.

docs/model.md §5. A generic pack scales a representative cell's Tremblay parameters to the pack:
``series`` = round(nominal voltage / the cell's nominal voltage) cells in series multiply the
voltage terms (E₀, K, A, R_b, V_max) and divide the charger's CV gains, so that each cell sees the
study's charger; the capacity Q = energy / nominal voltage then scales the string as parallel
strings do (:meth:`~simcore.battery.BatteryParams.for_capacity`).

The representative Li-ion (NMC/NCA, and LiPo, whose discharge curve is alike) cell is one cell of
the study's 3S pack (``simcore/data/battery/li_ion_3s.toml``): the generic ``li-ion`` pack of
35.46 Wh at 11.1 V *is* that pack.
"""

from __future__ import annotations

import dataclasses
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from simcore.battery import BatteryParams, load_battery

#: Cells of the study's reference pack, and their nominal voltage [V].
_REFERENCE_SERIES = 3
CELL_NOMINAL_V = {"li-ion": 3.7, "lipo": 3.7}


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class GenericPack(_Spec):
    """A pack of a chemistry given by its energy and nominal voltage."""

    chemistry: Literal["li-ion", "lipo"] = Field(description="li-ion (NMC/NCA) or lipo")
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


BatterySpec = GenericPack | TremblayPack


def series_cells(chemistry: str, nominal_voltage_v: float) -> int:
    """Cells in series of a generic pack: the nominal voltage over the cell's, rounded (at least 1)."""
    return max(1, round(nominal_voltage_v / CELL_NOMINAL_V[chemistry]))


def generic_pack(spec: GenericPack) -> BatteryParams:
    """The Tremblay parameters of a generic pack (module docstring)."""
    ratio = series_cells(spec.chemistry, spec.nominal_voltage_v) / _REFERENCE_SERIES
    reference = load_battery()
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
    return generic_pack(spec)
