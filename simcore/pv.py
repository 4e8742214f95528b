"""The PV chain: cell temperature, cell efficiency, array output at the maximum power point, MPPT
losses and the net power at the battery.

docs/model.md §5. The cell temperature is the study's convective-cooling model with the McAdams
wind-driven heat-transfer coefficient h = 5.7 + 3.8 V [W m-2 K-1] (it is pvlib's Faiman model with
U₀ = 22.8, U₁ = 15.2); the efficiency is the linear temperature derating of Evans (1981).

The per-step functions are scalar and written with plain arithmetic so that the energy engines
can call them from Python or compile them with ``numba.njit``; ``register_jitable`` also lets
other jit-compiled functions call them. They broadcast over numpy arrays too, except
:func:`mppt_loss_w`, whose branch needs a scalar.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from numba.extending import register_jitable

from simcore.data import load_record

#: Fraction of the incident irradiance that heats the cell in the study's cell-temperature model [-].
CELL_HEATING_FRACTION = 0.25
#: Still-air part of the McAdams convective heat-transfer coefficient [W m-2 K-1].
CONVECTION_STILL_AIR_W_M2K = 5.7
#: Airspeed slope of the McAdams convective heat-transfer coefficient [W m-2 K-1 / (m s-1)].
CONVECTION_AIRSPEED_W_M2K_PER_MS = 3.8


@dataclass(frozen=True)
class PVParams:
    """Parameters of the PV array and its MPPT converter (docs/model.md §5).

    Attributes
    ----------
    eta_ref : float
        Cell efficiency η_c,ref at the reference temperature [-].
    beta_ref_per_k : float
        Temperature coefficient of the efficiency β_ref [K-1].
    t_ref_c : float
        Reference cell temperature T_ref [°C].
    eta_camber : float
        Array factor η_c,a for the cells following the wing camber [-].
    mppt_a_w : float
        Constant MPPT loss a_MPPT [W].
    mppt_b : float
        Linear MPPT loss coefficient b_MPPT [-].
    mppt_c_per_w : float
        Quadratic MPPT loss coefficient c_MPPT [W-1].
    """

    eta_ref: float
    beta_ref_per_k: float
    t_ref_c: float
    eta_camber: float
    mppt_a_w: float
    mppt_b: float
    mppt_c_per_w: float

    def __post_init__(self) -> None:
        if not 0.0 < self.eta_ref < 1.0:
            raise ValueError(f"eta_ref must be in (0, 1), got {self.eta_ref}")
        if not 0.0 < self.eta_camber <= 1.0:
            raise ValueError(f"eta_camber must be in (0, 1], got {self.eta_camber}")
        if self.beta_ref_per_k < 0.0:
            raise ValueError(f"beta_ref_per_k must be >= 0, got {self.beta_ref_per_k}")
        if min(self.mppt_a_w, self.mppt_b, self.mppt_c_per_w) < 0.0:
            raise ValueError("MPPT loss coefficients must be >= 0")

    def replace(self, **changes: float) -> PVParams:
        """A copy with some fields changed (e.g. a perturbed ``eta_ref``)."""
        return dataclasses.replace(self, **changes)


def load_pv(name: str = "mono_si") -> PVParams:
    """The PV record ``simcore/data/pv/<name>.toml`` as :class:`PVParams`."""
    record = load_record("pv", name)
    fields = [f.name for f in dataclasses.fields(PVParams)]
    missing = sorted(set(fields) - set(record))
    if missing:
        raise KeyError(f"pv record {name!r} lacks {', '.join(missing)}")
    return PVParams(**{key: float(record[key]) for key in fields})


@register_jitable
def cell_temperature_c(t_air_c: float, irradiance_wm2: float, airspeed_ms: float) -> float:
    """Cell temperature T_c = T_air + 0.25 / (5.7 + 3.8 V) · I_T [°C].

    docs/model.md §5: convective cooling by the airflow over the wing.

    Parameters
    ----------
    t_air_c : float
        Air temperature at flight height [°C].
    irradiance_wm2 : float
        Irradiance on the wing I_T [W m-2].
    airspeed_ms : float
        True airspeed V [m s-1].
    """
    h_w_m2k = CONVECTION_STILL_AIR_W_M2K + CONVECTION_AIRSPEED_W_M2K_PER_MS * airspeed_ms
    return t_air_c + CELL_HEATING_FRACTION / h_w_m2k * irradiance_wm2


@register_jitable
def cell_efficiency(eta_ref: float, beta_ref_per_k: float, t_ref_c: float, t_cell_c: float) -> float:
    """Cell efficiency η_c,T = η_c,ref (1 − β_ref (T_c − T_ref)) [-].

    docs/model.md §5.

    Parameters
    ----------
    eta_ref : float
        Efficiency at the reference temperature [-].
    beta_ref_per_k : float
        Temperature coefficient [K-1].
    t_ref_c, t_cell_c : float
        Reference and actual cell temperature [°C].
    """
    return eta_ref * (1.0 - beta_ref_per_k * (t_cell_c - t_ref_c))


@register_jitable
def array_power_w(eta_camber: float, eta_cell: float, area_m2: float, irradiance_wm2: float) -> float:
    """Array output at the maximum power point P_solar = η_c,a η_c,T S_PV I_T [W].

    docs/model.md §5.

    Parameters
    ----------
    eta_camber : float
        Camber (array) factor η_c,a [-].
    eta_cell : float
        Cell efficiency at the cell temperature η_c,T [-].
    area_m2 : float
        PV area S_PV = α_S S [m2].
    irradiance_wm2 : float
        Irradiance on the wing I_T [W m-2].
    """
    return eta_camber * eta_cell * area_m2 * irradiance_wm2


@register_jitable
def solar_power_w(
    irradiance_wm2: float,
    t_air_c: float,
    airspeed_ms: float,
    area_m2: float,
    eta_ref: float,
    beta_ref_per_k: float,
    t_ref_c: float,
    eta_camber: float,
) -> float:
    """Array output at the maximum power point from the irradiance and the flight condition [W].

    docs/model.md §5: :func:`cell_temperature_c`, then :func:`cell_efficiency`, then
    :func:`array_power_w`.

    Parameters
    ----------
    irradiance_wm2 : float
        Irradiance on the wing I_T [W m-2].
    t_air_c : float
        Air temperature at flight height [°C].
    airspeed_ms : float
        True airspeed [m s-1].
    area_m2 : float
        PV area S_PV [m2].
    eta_ref, beta_ref_per_k, t_ref_c, eta_camber : float
        The fields of :class:`PVParams` of the same names.
    """
    t_cell_c = cell_temperature_c(t_air_c, irradiance_wm2, airspeed_ms)
    eta_cell = cell_efficiency(eta_ref, beta_ref_per_k, t_ref_c, t_cell_c)
    return array_power_w(eta_camber, eta_cell, area_m2, irradiance_wm2)


@register_jitable
def mppt_loss_w(p_solar_w: float, a_w: float, b: float, c_per_w: float) -> float:
    """MPPT converter loss P_loss = a + b P_solar + c P_solar² [W], 0 when P_solar ≤ 0.

    docs/model.md §5. The loss is charged to the array output (not the net power), the physically
    consistent reading of the study. The constant term makes the loss exceed the array output at
    very low irradiance; the converter then draws the difference from the battery.

    Parameters
    ----------
    p_solar_w : float
        Array output at the maximum power point [W].
    a_w, b, c_per_w : float
        MPPT loss coefficients [W], [-], [W-1].
    """
    if p_solar_w <= 0.0:
        return 0.0
    return a_w + b * p_solar_w + c_per_w * p_solar_w * p_solar_w


@register_jitable
def net_power_w(p_solar_w: float, p_loss_w: float, p_prop_w: float, p_sub_w: float) -> float:
    """Net power at the battery P = P_solar − P_loss − P_P − P_sub [W], > 0 charges.

    docs/model.md §5.

    Parameters
    ----------
    p_solar_w : float
        Array output [W].
    p_loss_w : float
        MPPT loss [W].
    p_prop_w : float
        Electrical power drawn by the propulsion P_P [W].
    p_sub_w : float
        Subsystem (avionics, payload) power P_sub [W].
    """
    return p_solar_w - p_loss_w - p_prop_w - p_sub_w
