"""Battery packs of aircraft records: library cells, a generic pack of a chemistry, or Tremblay parameters given.

docs/model.md §5 ("Battery packs of aircraft records"). One model throughout: the Tremblay &
Dessaint (2009) equation the engines simulate (:func:`simcore.battery.terminal_voltage_v`, where K
multiplies (it + i*) on discharge). :func:`fit_tremblay` inverts that very equation at three points
of a datasheet's constant-current discharge curve, so a fit passes through its points.

- A **library cell** (``simcore/data/battery/cells.toml``) is the fit of its own datasheet points; a
  pack of ``series`` × ``parallel`` cells multiplies the voltage terms (E₀, K, A, R_b, V_max) by
  ``series`` and divides the charger's CV gains by it, then scales as parallel strings do
  (:meth:`~simcore.battery.BatteryParams.scaled`).
- A **generic pack** of a chemistry is such a string of the chemistry's representative library
  cell, round(V / the chemistry's cell voltage) cells in series, with as many strings in parallel
  as make its usable energy at 0.2 C — full to the cell's cut-off voltage, along the simulated
  curve — its nominal energy (a datasheet's nominal energy is the rated 0.2 C capacity times the
  mean discharge voltage).
- **Tremblay parameters** given are taken as they are, once they pass the plausibility checks of
  :class:`TremblayParams`.

Every cell's CV charger has the study's loop gain (``li_ion_3s.toml``): K_p R_b of the study's
pack, and its K_i / K_p (:func:`stable_cv_gains`), so that the charger's one-step mode is the study's
stable one whatever the cell's resistance; series and parallel scaling keep K_p R_b as it is.
"""

from __future__ import annotations

import dataclasses
import tomllib
from functools import cache
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidatorFunctionWrapHandler,
    WrapValidator,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError
from scipy import integrate, optimize

from simcore.battery import BatteryParams, load_battery, terminal_voltage_v
from simcore.data import DATA_DIR

#: A chemistry's cell voltage, by which a generic pack's nominal voltage counts its cells in series [V].
CELL_NOMINAL_V = {"li-ion": 3.6, "lipo": 3.7, "lifepo4": 3.2}
#: The library cell whose curve a generic pack of each chemistry takes (LiPo cells discharge like
#: LiCoO₂ 18650 cells: the same curve at the LiPo cell voltage).
REPRESENTATIVE_CELL = {"li-ion": "cgr18650da", "lipo": "cgr18650da", "lifepo4": "anr26650m1"}
#: Discharge rate at which a pack's usable energy is its nominal energy [C].
NOMINAL_RATE_C = 0.2
#: Specific energy no cell known exceeds [Wh kg-1]: Amprius' silicon-anode cells, 450 Wh/kg shipped
#: in 2022 and 500 Wh/kg announced (docs/model.md §5); today's best graphite cells reach about 300.
BEST_CELL_SPECIFIC_ENERGY_WH_PER_KG = 500.0


def _error(message: str) -> PydanticCustomError:
    return PydanticCustomError("value_error", message)


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class GenericPack(_Spec):
    """A pack of a chemistry given by its nominal energy and voltage (module docstring)."""

    chemistry: Literal["li-ion", "lipo", "lifepo4"] = Field(description="li-ion (NMC/NCA/LCO), lipo or lifepo4")
    energy_wh: float = Field(gt=0.0, le=100_000.0, description="nominal energy [Wh]")
    nominal_voltage_v: float = Field(gt=0.0, le=1000.0, description="nominal pack voltage [V]")
    mass_kg: float | None = Field(None, gt=0.0, le=1000.0, description="pack mass, for the specific-energy check")

    @model_validator(mode="after")
    def _plausible(self) -> GenericPack:
        cell_v = CELL_NOMINAL_V[self.chemistry]
        if self.nominal_voltage_v < cell_v:
            raise _error(
                f"nominal_voltage_v ({self.nominal_voltage_v:g} V) is below one {self.chemistry} cell's "
                f"{cell_v:g} V: a pack has at least one cell in series"
            )
        if self.mass_kg is not None:
            check_specific_energy(self.energy_wh, self.mass_kg, "battery.energy_wh / battery.mass_kg")
        return self


def check_specific_energy(energy_wh: float, mass_kg: float, what: str) -> None:
    """Refuse an energy per mass above the best cells known (:data:`BEST_CELL_SPECIFIC_ENERGY_WH_PER_KG`)."""
    specific = energy_wh / mass_kg
    if specific > BEST_CELL_SPECIFIC_ENERGY_WH_PER_KG:
        raise _error(
            f"{what} is {specific:.0f} Wh/kg, above the {BEST_CELL_SPECIFIC_ENERGY_WH_PER_KG:.0f} Wh/kg of the best "
            "cells known"
        )


class TremblayParams(_Spec):
    """The model's own parameters (docs/model.md §5); filter and charger's loop default to the study's.

    Refused as physically absurd: an exponential zone, a polarisation at half charge or a 1 C
    resistive drop of half the constant voltage E₀ or more; an exponential zone longer than the
    pack (B Q < 1) or shorter than a thousandth of it; a CV limit more than 25 % from the full
    pack's rest voltage E₀ + A; a CV gain K_p with K_p R_b ≥ 1, whose one-step mode would not decay
    (the charger would swing between its limits, :func:`stable_cv_gains`).
    """

    capacity_ah: float = Field(gt=0.0, le=10_000.0)
    e0_v: float = Field(gt=0.0, le=1000.0)
    k_v_per_ah: float = Field(gt=0.0, le=100.0)
    a_v: float = Field(ge=0.0, le=1000.0)
    b_per_ah: float = Field(gt=0.0, le=10_000.0)
    r_ohm: float = Field(ge=0.0, le=100.0)
    v_max_v: float = Field(gt=0.0, le=1000.0)
    eta_charge: float = Field(0.95, gt=0.0, le=1.0)
    t_filter_s: float = Field(30.0, ge=0.0, le=3600.0)
    ageing: float = Field(1.0, gt=0.0, le=1.0)
    kp_a_per_v: float | None = Field(
        None, ge=0.0, le=1e6, description="CV proportional gain K_p [A/V]; default the study's loop gain over r_ohm"
    )
    ki_a_per_vs: float | None = Field(
        None, ge=0.0, le=1e6, description="CV integral gain K_i [A/(V s)]; default K_p times the study's K_i / K_p"
    )

    @model_validator(mode="after")
    def _plausible(self) -> TremblayParams:
        half_e0 = 0.5 * self.e0_v
        checks = (
            (self.a_v < half_e0, f"a_v ({self.a_v:g} V) is half of e0_v ({self.e0_v:g} V) or more"),
            (
                self.k_v_per_ah * self.capacity_ah < half_e0,
                f"the polarisation at half charge K Q = {self.k_v_per_ah * self.capacity_ah:.4g} V is half of e0_v "
                "or more",
            ),
            (
                self.r_ohm * self.capacity_ah < half_e0,
                f"the 1 C resistive drop R_b Q = {self.r_ohm * self.capacity_ah:.4g} V is half of e0_v or more",
            ),
            (
                1.0 <= self.b_per_ah * self.capacity_ah <= 3000.0,
                f"b_per_ah · capacity_ah = {self.b_per_ah * self.capacity_ah:.4g}: the exponential zone must end "
                "within the pack and last at least a thousandth of it (1 … 3000)",
            ),
            (
                0.8 <= self.v_max_v / (self.e0_v + self.a_v) <= 1.25,
                f"v_max_v ({self.v_max_v:g} V) is more than 25 % from the full pack's rest voltage "
                f"e0_v + a_v = {self.e0_v + self.a_v:.4g} V",
            ),
            (
                self.kp_a_per_v is None or self.kp_a_per_v * self.r_ohm < 1.0,
                f"kp_a_per_v · r_ohm = {(self.kp_a_per_v or 0.0) * self.r_ohm:.4g}: the CV controller's one-step "
                f"loop gain must stay below 1, or the charger swings between its limits (the study's is "
                f"{_study_cv_loop_gain():.3g}; leave kp_a_per_v out to take it)",
            ),
        )
        for ok, message in checks:
            if not ok:
                raise _error(message)
        return self

    def params(self) -> BatteryParams:
        """These parameters as the engines take them, the CV gains not given from :func:`stable_cv_gains`."""
        kp = stable_cv_gains(self.r_ohm)[0] if self.kp_a_per_v is None else self.kp_a_per_v
        ki = kp * _study_ki_over_kp() if self.ki_a_per_vs is None else self.ki_a_per_vs
        return BatteryParams(**{**self.model_dump(), "kp_a_per_v": kp, "ki_a_per_vs": ki})


class TremblayPack(_Spec):
    tremblay: TremblayParams


class CellPack(_Spec):
    """``series`` × ``parallel`` cells of the built-in library (``simcore/data/battery/cells.toml``)."""

    cell: str = Field(description="a cell of the built-in library (GET /api/v1/cells); any letter case")
    series: int = Field(ge=1, le=400)
    parallel: int = Field(1, ge=1, le=400)

    @field_validator("cell", mode="before")
    @classmethod
    def _known_cell(cls, value: Any) -> Any:
        if not isinstance(value, str):
            return value
        name = find_cell(value)
        if name is None:
            raise _error(
                f"unknown cell {value!r}; allowed: {', '.join(sorted(cell_library()))} (GET /api/v1/cells and "
                "sortie battery cells list them; any letter case, optionally after the maker's name)"
            )
        return name


#: The keys that say which form of pack a battery block means, in the order they are looked for.
_PACK_KEYS = (("cell", "cell"), ("tremblay", "tremblay"), ("chemistry", "generic"), ("energy_wh", "generic"))
_PACK_TAGS = {CellPack: "cell", TremblayPack: "tremblay", GenericPack: "generic"}
_PACK_FORMS = {tag: form for form, tag in _PACK_TAGS.items()}


def pack_form(value: Any) -> str | None:
    """Which form of pack a battery block is (``cell``, ``tremblay`` or ``generic``): the one its keys name."""
    if isinstance(value, _Spec):
        return _PACK_TAGS.get(type(value))
    if isinstance(value, dict):
        for key, tag in _PACK_KEYS:
            if key in value:
                return tag
    return None


def _validate_pack(value: Any, _handler: ValidatorFunctionWrapHandler) -> _Spec:
    """Validate a battery block as the one form its keys name (docs/model.md §5).

    So a mistake is reported once, on the field of the form meant (``battery.series``), rather
    than as the errors of every form the block might have been.
    """
    form = pack_form(value)
    if form is None:
        raise PydanticCustomError(
            "battery_form",
            'a battery block is {"cell": NAME, "series": S, "parallel": P} (a cell of GET /api/v1/cells), '
            '{"chemistry": "li-ion" | "lipo" | "lifepo4", "energy_wh": E, "nominal_voltage_v": V} or '
            '{"tremblay": {...}}',
        )
    return _PACK_FORMS[form].model_validate(value)


#: A record's ``battery`` block: library cells, a generic pack or Tremblay parameters (module docstring).
BatterySpec = Annotated[GenericPack | CellPack | TremblayPack, WrapValidator(_validate_pack)]


class DatasheetPoints(_Spec):
    """What a cell's datasheet gives for the fit of Tremblay & Dessaint (2009), at one discharge current.

    Points of the constant-current discharge curve: fully charged, end of the exponential zone,
    end of the nominal zone; the maximum capacity, internal resistance and that current.
    """

    full_voltage_v: float = Field(gt=0.0, le=1000.0, description="V_full, fully charged")
    exponential_voltage_v: float = Field(gt=0.0, le=1000.0, description="V_exp, end of the exponential zone")
    exponential_capacity_ah: float = Field(gt=0.0, le=10_000.0, description="Q_exp, charge drawn at V_exp")
    nominal_voltage_v: float = Field(gt=0.0, le=1000.0, description="V_nom, end of the nominal zone")
    nominal_capacity_ah: float = Field(gt=0.0, le=10_000.0, description="Q_nom, charge drawn at V_nom")
    capacity_ah: float = Field(gt=0.0, le=10_000.0, description="Q, maximum capacity")
    r_ohm: float = Field(ge=0.0, le=100.0, description="internal resistance")
    current_a: float = Field(gt=0.0, le=100_000.0, description="discharge current of the curve")
    charge_voltage_v: float | None = Field(None, gt=0.0, le=1000.0, description="CV charge limit; default V_full")

    @model_validator(mode="after")
    def _ordered(self) -> DatasheetPoints:
        if not self.full_voltage_v > self.exponential_voltage_v > self.nominal_voltage_v:
            raise _error("need full_voltage_v > exponential_voltage_v > nominal_voltage_v")
        if not self.exponential_capacity_ah < self.nominal_capacity_ah < self.capacity_ah:
            raise _error("need exponential_capacity_ah < nominal_capacity_ah < capacity_ah")
        return self

    @property
    def points(self) -> tuple[tuple[float, float], ...]:
        """(charge drawn [Ah], voltage [V]) of the three points."""
        return (
            (0.0, self.full_voltage_v),
            (self.exponential_capacity_ah, self.exponential_voltage_v),
            (self.nominal_capacity_ah, self.nominal_voltage_v),
        )


class FitError(ValueError):
    """Datasheet points that no discharge curve of the model passes through (K ≤ 0 or A < 0)."""


def curve_voltage_v(it_ah: float | np.ndarray, current_a: float, params: BatteryParams | TremblayParams) -> Any:
    """The settled constant-current discharge curve [V]: the simulated equation at i* = i (docs/model.md §5).

    A constant current reaches i* = i within a few filter time constants, which a datasheet curve
    does not resolve; this is the curve :func:`fit_tremblay` passes through the points.
    """
    p = params
    voltage = np.vectorize(terminal_voltage_v, otypes=[float])
    return voltage(it_ah, current_a, current_a, p.e0_v, p.k_v_per_ah, p.capacity_ah, p.a_v, p.b_per_ah, p.r_ohm)


def fit_tremblay(points: DatasheetPoints) -> TremblayParams:
    """Tremblay parameters whose simulated discharge curve passes through the datasheet points.

    docs/model.md §5. B = 3/Q_exp (the exponential term has decayed to e⁻³ at the end of the
    exponential zone, Tremblay & Dessaint 2009); R_b is the datasheet's. The settled curve at the
    points' current i (:func:`curve_voltage_v`),

        V(it) = E₀ − R_b i − K Q/(Q − it) (it + i) + A e^(−B it),

    is linear in (E₀, K, A), so the three points give them exactly: its coefficients are read from
    :func:`~simcore.battery.terminal_voltage_v` itself, so that the fit and the simulation are one
    equation. (The extraction formulas of Tremblay's 2007 model, where K multiplies Q/(Q − it)
    alone, missed the nominal point of this equation by hundreds of millivolts.)

    Raises
    ------
    FitError
        When the solution has K ≤ 0 or A < 0: no curve of the model passes through the points.
    """
    q, i, r = points.capacity_ah, points.current_a, points.r_ohm
    b_per_ah = 3.0 / points.exponential_capacity_ah
    # Columns: the equation with unit E₀, K or A alone (and no resistance), at each point.
    basis = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    matrix = np.array(
        [[terminal_voltage_v(it, i, i, e0, k, q, a, b_per_ah, 0.0) for e0, k, a in basis] for it, _ in points.points]
    )
    e0_v, k_v_per_ah, a_v = np.linalg.solve(matrix, [v + r * i for _, v in points.points])
    if not (k_v_per_ah > 0.0 and a_v >= 0.0 and e0_v > 0.0):
        raise FitError(
            f"no discharge curve of the model passes through these points (E0 = {e0_v:.4g} V, K = {k_v_per_ah:.4g} "
            f"V/Ah, A = {a_v:.4g} V): the nominal zone must fall faster toward Q than the exponential zone"
        )
    return TremblayParams(
        capacity_ah=q,
        e0_v=float(e0_v),
        k_v_per_ah=float(k_v_per_ah),
        a_v=float(a_v),
        b_per_ah=b_per_ah,
        r_ohm=r,
        v_max_v=points.charge_voltage_v or points.full_voltage_v,
    )


def fit_residuals_mv(points: DatasheetPoints, params: TremblayParams) -> list[float]:
    """The fitted curve less each datasheet point [mV] (full, exponential, nominal)."""
    return [1000.0 * (float(curve_voltage_v(it, points.current_a, params)) - v) for it, v in points.points]


@cache
def cell_library() -> dict[str, dict[str, Any]]:
    """The built-in cells by name, as their datasheet values."""
    with (DATA_DIR / "battery" / "cells.toml").open("rb") as fh:
        return tomllib.load(fh)


def cell_points(name: str) -> DatasheetPoints:
    """The datasheet points of a library cell."""
    entry = cell_library()[name]
    return DatasheetPoints(**{key: entry[key] for key in DatasheetPoints.model_fields if key in entry})


@cache
def cell_params(name: str) -> BatteryParams:
    """One library cell: the fit of its points, with a charger of the study's loop gain (:func:`stable_cv_gains`)."""
    return fit_tremblay(cell_points(name)).params()


@cache
def _study_cv_loop_gain() -> float:
    """K_p R_b of the study's pack (``li_ion_3s.toml``): 16 A/V × 0.037 Ω = 0.592."""
    study = load_battery()
    return study.kp_a_per_v * study.r_ohm


@cache
def _study_ki_over_kp() -> float:
    """K_i / K_p of the study's charger [s-1]: 0.6 / 16."""
    study = load_battery()
    return study.ki_a_per_vs / study.kp_a_per_v


def stable_cv_gains(r_ohm: float) -> tuple[float, float]:
    """The CV gains (K_p [A/V], K_i [A/(V s)]) of a pack of internal resistance ``r_ohm`` (docs/model.md §5,
    "Battery packs of aircraft records").

    The charger sees the terminal voltage of the previous step (the one-step lag), so the PI current
    of a step moves the next step's voltage by −R_b i: the loop's one-step mode is z ≈ −K_p R_b, and
    at K_p R_b ≥ 1 it does not decay — the current swings between 0 and the commanded charge at every
    step, whatever the step size. The study tuned its pack's gains to K_p R_b = 0.592 (|z| ≤ 0.67 with
    the polarisation, docs/model.md §5); a pack of another resistance gets the same loop gain,
    K_p = 0.592 / R_b, and the study's K_i / K_p. Without resistance (R_b = 0) the study's gains.
    """
    study = load_battery()
    if r_ohm <= 0.0:
        return study.kp_a_per_v, study.ki_a_per_vs
    kp = _study_cv_loop_gain() / r_ohm
    return kp, kp * _study_ki_over_kp()


def usable_energy_wh(params: BatteryParams, cutoff_voltage_v: float, rate_c: float = NOMINAL_RATE_C) -> float:
    """Energy a full pack delivers at ``rate_c`` down to the cut-off voltage, along the settled curve [Wh].

    ∫ V(it) i dt = ∫₀^it_cut V(it) d(it), it_cut where V = ``cutoff_voltage_v`` (docs/model.md §5).
    """
    current = rate_c * params.capacity_ah
    q = params.capacity_ah * params.ageing

    def above_cutoff(it: float) -> float:
        return float(curve_voltage_v(it, current, params)) - cutoff_voltage_v

    if above_cutoff(0.0) <= 0.0:
        return 0.0
    it_end = q * (1.0 - 1e-12)
    # A curve that never falls to the cut-off (a vanishing K) delivers its whole capacity.
    it_cut = it_end if above_cutoff(it_end) > 0.0 else optimize.brentq(above_cutoff, 0.0, it_end, xtol=1e-12 * q)
    energy, _ = integrate.quad(lambda it: float(curve_voltage_v(it, current, params)), 0.0, it_cut, limit=200)
    return float(energy)


@cache
def cell_usable_energy_wh(name: str) -> float:
    """A library cell's usable energy at 0.2 C to its cut-off voltage [Wh]."""
    return usable_energy_wh(cell_params(name), float(cell_library()[name]["cutoff_voltage_v"]))


def _string(cell: BatteryParams, series: int) -> BatteryParams:
    """``series`` cells in series: voltage terms × series, CV gains ÷ series (each cell sees its charger)."""
    return dataclasses.replace(
        cell,
        e0_v=cell.e0_v * series,
        k_v_per_ah=cell.k_v_per_ah * series,
        a_v=cell.a_v * series,
        r_ohm=cell.r_ohm * series,
        v_max_v=cell.v_max_v * series,
        kp_a_per_v=cell.kp_a_per_v / series,
        ki_a_per_vs=cell.ki_a_per_vs / series,
    )


def cell_pack(spec: CellPack) -> BatteryParams:
    """``series`` × ``parallel`` library cells (module docstring)."""
    return _string(cell_params(spec.cell), spec.series).scaled(spec.parallel)


def series_cells(chemistry: str, nominal_voltage_v: float) -> int:
    """Cells in series of a generic pack: the nominal voltage over the chemistry's cell voltage, rounded."""
    return max(1, round(nominal_voltage_v / CELL_NOMINAL_V[chemistry]))


def generic_pack(spec: GenericPack) -> BatteryParams:
    """The Tremblay parameters of a generic pack: usable energy at 0.2 C = nominal energy (module docstring)."""
    name = REPRESENTATIVE_CELL[spec.chemistry]
    series = series_cells(spec.chemistry, spec.nominal_voltage_v)
    strings = spec.energy_wh / (series * cell_usable_energy_wh(name))
    return _string(cell_params(name), series).scaled(strings)


def pack_params(spec: BatterySpec) -> BatteryParams:
    """The :class:`~simcore.battery.BatteryParams` of a record's ``battery`` block."""
    if isinstance(spec, TremblayPack):
        return spec.tremblay.params()
    if isinstance(spec, CellPack):
        return cell_pack(spec)
    return generic_pack(spec)


def pack_energy_wh(spec: BatterySpec) -> float:
    """A record's pack energy [Wh]: a generic pack's nominal energy, else its usable energy at 0.2 C.

    A Tremblay pack names no cut-off voltage; it is taken where its settled 0.2 C curve falls to
    three quarters of E₀ (3.0 V of a 4.0 V cell).
    """
    if isinstance(spec, GenericPack):
        return spec.energy_wh
    if isinstance(spec, CellPack):
        return cell_usable_energy_wh(spec.cell) * spec.series * spec.parallel
    params = pack_params(spec)
    return usable_energy_wh(params, 0.75 * params.e0_v)


def check_pack_in_aircraft(spec: BatterySpec, aircraft_mass_kg: float) -> None:
    """Refuse a pack that even the best cells known could not store in the whole aircraft's mass.

    Raises
    ------
    pydantic_core.PydanticCustomError
        When the pack energy over the aircraft mass exceeds :data:`BEST_CELL_SPECIFIC_ENERGY_WH_PER_KG`,
        or a generic pack's own mass exceeds the aircraft's.
    """
    if isinstance(spec, GenericPack) and spec.mass_kg is not None and spec.mass_kg > aircraft_mass_kg:
        raise _error(
            f"battery.mass_kg ({spec.mass_kg:g} kg) is more than the aircraft's mass_kg ({aircraft_mass_kg:g})"
        )
    check_specific_energy(pack_energy_wh(spec), aircraft_mass_kg, "the pack energy per kilogram of the whole aircraft")


def cell_summary(name: str) -> dict[str, Any]:
    """A library cell as ``GET /api/v1/cells`` and ``sortie battery cells`` show it."""
    entry = cell_library()[name]
    points = cell_points(name)
    params = cell_params(name)
    return {
        "name": name,
        "description": entry["description"],
        "chemistry": entry["chemistry"],
        "nominal_voltage_v": entry["spec_voltage_v"],
        "capacity_ah": entry["capacity_ah"],
        "charge_voltage_v": entry["charge_voltage_v"],
        "cutoff_voltage_v": entry["cutoff_voltage_v"],
        "usable_energy_wh": round(cell_usable_energy_wh(name), 4),
        "datasheet_points": points.model_dump(exclude_none=True),
        "tremblay": {
            key: getattr(params, key) for key in ("capacity_ah", "e0_v", "k_v_per_ah", "a_v", "b_per_ah", "r_ohm")
        },
        "fit_residuals_mv": [round(x, 3) for x in fit_residuals_mv(points, fit_tremblay(points))],
        "source": entry["source"],
    }


def find_cell(name: str) -> str | None:
    """The library name of ``name`` in any letter case, or None.

    The name may come after the maker's name as the cell's description gives it ("A123 ANR26650M1",
    "panasonic cgr18650da"); spaces and case do not matter.
    """
    words = name.strip().lower().split()
    if not words:
        return None
    library = cell_library()
    key = words[-1]
    if key not in library:
        return None
    maker = words[:-1]
    described = library[key]["description"].lower().split()
    return key if maker == described[: len(maker)] else None


__all__ = [
    "BEST_CELL_SPECIFIC_ENERGY_WH_PER_KG",
    "CELL_NOMINAL_V",
    "REPRESENTATIVE_CELL",
    "BatterySpec",
    "CellPack",
    "DatasheetPoints",
    "FitError",
    "GenericPack",
    "TremblayPack",
    "TremblayParams",
    "cell_library",
    "cell_pack",
    "cell_params",
    "cell_summary",
    "check_pack_in_aircraft",
    "curve_voltage_v",
    "find_cell",
    "fit_residuals_mv",
    "fit_tremblay",
    "generic_pack",
    "pack_energy_wh",
    "pack_form",
    "pack_params",
    "series_cells",
    "usable_energy_wh",
]
