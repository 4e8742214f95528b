"""The energy simulation of docs/model.md §6 — the fast, vectorised engine.

The flight profile, the sun, the clear sky and the air temperature are the same for every run of
a batch, so they are computed once per time chunk (vectorised over time); only the irradiance
adjustment, the clouds and the uncertainty multipliers differ between runs. The per-run battery
recursion is a numba kernel, parallel over runs, that calls the very PV and battery functions the
reference engine (:mod:`simcore.engines.reference`) calls.

Time step. The reference steps at the profile's 0.1 s. This engine steps at ``energy_step_s``
(default 1 s, docs/model.md §6 allows a coarser step where the benchmark shows ≤ 0.5 % flight-time
difference): the exogenous inputs of each step are the means of its 0.1 s profile samples, so the
energy drawn in turns and roll transitions is kept, not aliased. Both engines break the
algebraic V–i loop with the previous step's terminal voltage (see ``battery.battery_step``), and
both take the flight time at the linearly interpolated crossing of SOC_min.

Night. A chunk in which the sun stays below the horizon (by a margin, so that no sample of the
0.1 s profile sees it) has no solar input whatever the clouds and the irradiance adjustment, and
the battery only discharges: the engine then steps ``NIGHT_STEP_S`` at a time with the block means
of the propulsion power, which keeps the energy drawn exactly and changes only the one-step lag of
the terminal voltage (docs/model.md §6; ``bench/engine.py`` measures the difference).

Long steps. In daylight a run clear of the charger's CV limit (:func:`_clear_of_cv`: discharging,
or charging with the CV integrator at rest and the PI current below the command by a margin)
takes one ``CLEAR_STEP_S`` step with the block means of that longer step; a run near CV keeps
``energy_step_s`` steps (docs/model.md §6, "Long steps clear of CV").

Kinks of the limiter. The battery current is not affine in the net power where the limiter
changes branch: at zero (discharge i = P/(V η), charge i = P η / V) and, near CV, where the PI
current takes over from the command. A block mean across such a kink smooths it away — the
discharging samples' deficit offsets the charging samples' curtailed surplus — and always in the
optimistic direction. A long step whose net power may cross a kink (within its change from the
last step) is not taken; a step of ``energy_step_s`` that may cross one gets a net power linear
through it at its block mean (from the last step's to the next one's): across zero, clear of CV,
one step of the net power that stores or draws the line's charge (:func:`_across_zero_w`); where
the charger may act (:func:`_cv_kink_w`), the profile's substeps of the line (docs/model.md §6,
"Steps across a kink").

Wind. With ``setup.wind`` each run flies, hour by hour, the blend of the wind nodes around its
wind (:mod:`simcore.engines.wind_inputs`): the nodes' inputs are computed per chunk for all runs and
each step blends a run's four (or, for a wind every run shares, one pre-blended node), with the
turbulence's power added to P_P and the flight ended where the pattern becomes unflyable
(docs/model.md §4.6.8). Still air reads the profile's inputs as before.

Besides the flight times the engine records, for the SOC fan and the events of the result
(:mod:`simcore.engines.soc_trace`), each still-flying run's SOC bin at every whole minute of mission
time, each run's lowest SOC and when it happened, and when it first reached a full charge; and in
a ledger per run (:data:`LEDGER_COLUMNS`) its energy and the margins of perpetual flight
(docs/model.md §7).
"""

from __future__ import annotations

import dataclasses
import functools
import os
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np

from simcore import battery, clearsky, pv
from simcore.engines import soc_trace, wind_inputs
from simcore.engines.draws import RunDraws
from simcore.engines.sky import sky_along
from simcore.mission_setup import MissionSetup

#: Default energy step of the fast engine [s].
ENERGY_STEP_S = 1.0
#: Energy step of the fast engine while the sun is below the horizon [s] (divides a minute and a chunk).
NIGHT_STEP_S = 10.0
#: Energy step a run takes where the charger's CV limit cannot act in it (:func:`_clear_of_cv`) [s]:
#: a multiple of ``ENERGY_STEP_S`` dividing a minute (docs/model.md §6, "Long steps clear of CV").
CLEAR_STEP_S = 3.0
#: Margin of the long step below the CV limit, as a fraction of V_max [-].
CV_GUARD = 0.01
#: Energy step of a run whose charger curtails the whole surplus (:func:`_curtailed`) [s]: divides a
#: minute (docs/model.md §6, "Hold steps of a settled pack").
HOLD_STEP_S = 60.0
#: How many times the charge the CV loop asks for the least charge commanded in a CV step must be, at
#: its start and its end (docs/model.md §6, "CV steps") [-].
CV_STEP_MARGIN = 2.0
#: Current, as a C-rate, under which a pack at the CV limit counts as settled [h-1]: the filtered
#: current, the charger's proportional and integral currents each below HOLD_C_RATE · Q.
HOLD_C_RATE = 1e-4
#: Solar altitude below which a chunk counts as night, checked every ``_NIGHT_CHECK_S`` [deg]: the sun
#: moves at most 0.25° a minute, and the aircraft's latitude drifts by far less than the margin.
NIGHT_MARGIN_DEG = 0.5
_NIGHT_CHECK_S = 10.0
_SECONDS_PER_HOUR = battery.SECONDS_PER_HOUR  # for the ledger's watt-hours (a constant to numba)
#: Mission time simulated per chunk between progress reports and cancellation checks [s].
CHUNK_S = 600.0
#: Chunks whose run-independent inputs are kept per process (:func:`chunk_environment`): the longest
#: flight's (96 h, about 30 MB of 1 s daylight inputs). Fewer, and a flight longer than the memo would
#: find none of its chunks when it is flown again (they are looked up in the order they were kept).
ENVIRONMENT_MEMO_SIZE = 576
#: Columns of the per-run battery table (:attr:`BatchState.battery_args`, one row per run): the fields
#: of :class:`~simcore.battery.BatteryParams` in declaration order, as
#: :meth:`~simcore.battery.BatteryParams.step_args` gives them to :func:`~simcore.battery.battery_step`.
BATTERY_COLUMNS = tuple(field.name for field in dataclasses.fields(battery.BatteryParams))
# Column of each parameter, looked up by name (numba reads these module constants at compile time).
(_CAPACITY, _E0, _K, _A, _B, _R, _V_MAX, _ETA_CHARGE, _T_FILTER, _AGEING, _KP, _KI) = (
    BATTERY_COLUMNS.index(name)
    for name in (
        "capacity_ah", "e0_v", "k_v_per_ah", "a_v", "b_per_ah", "r_ohm",
        "v_max_v", "eta_charge", "t_filter_s", "ageing", "kp_a_per_v", "ki_a_per_vs",
    )
)  # fmt: skip

#: Columns of the per-run record of energy and daily margins (:attr:`BatchState.ledger`, docs/model.md §7).
LEDGER_COLUMNS = (
    "pv_wh",  # array output at the maximum power point, clouds included
    "pv_clear_sky_wh",  # the same with the run's clear sky (no clouds)
    "consumed_wh",  # propulsion and subsystems
    "night_wh",  # battery energy drawn while the sun is down, since the last morning balance point
    "night_s",  # time the sun was down in that span
    "waiting_morning",  # 1 after sunset until the morning's energy balance point, else 0
    "day_full_s",  # time at full charge in daylight, this day
    "day_flown",  # 1 once a daylight step of this day was flown
    "excess_time_h",  # smallest excess time of the mornings reached; NaN before the first
    "charge_margin_h",  # smallest charge margin of the days ended in flight; NaN before the first
)
(_PV, _PV_CLEAR, _CONSUMED, _NIGHT_WH, _NIGHT_S, _WAITING, _DAY_FULL, _DAY_FLOWN, _EXCESS, _MARGIN) = range(
    len(LEDGER_COLUMNS)
)

#: Environment variable of the threads one process's kernel uses (default: every core numba found).
THREADS_ENV = "SORTIE_THREADS"
_threads: int | None = None  # set_threads(); None: THREADS_ENV, else every core


def set_threads(threads: int | None) -> int:
    """Threads of the kernel in this process (None: ``SORTIE_THREADS``, else every core); returns the number used.

    The runs of a batch are independent and each is computed by one thread alone, so the results
    do not depend on it (docs/model.md §6, "Threads"); at most the cores numba started with are used.
    """
    global _threads
    if threads is not None and threads < 1:
        raise ValueError(f"threads must be >= 1, got {threads}")
    _threads = threads
    return kernel_threads()


def kernel_threads() -> int:
    """The threads the kernel uses now (:func:`set_threads`)."""
    threads = _threads
    if threads is None:
        text = os.environ.get(THREADS_ENV, "").strip()
        if text:
            threads = int(text) if text.isdigit() and int(text) >= 1 else None
            if threads is None:
                raise ValueError(f"{THREADS_ENV} must be a whole number >= 1, got {text!r}")
    return min(threads or numba.config.NUMBA_NUM_THREADS, numba.config.NUMBA_NUM_THREADS)


# The kernel is compiled with IEEE arithmetic, no fastmath: with contraction to fused multiply-adds
# or reassociation, LLVM's choices differ between specialisations of the same function (array
# layouts a process happened to compile first), and a run's result would change in its last bits
# with how the work was split across processes. Strict arithmetic costs nothing measurable here.
_compile = functools.partial(numba.njit, cache=True, error_model="numpy")
_battery_step = _compile(battery.battery_step_with_gain)
_filter_gain = _compile(battery.filter_gain)
_commanded_current_a = _compile(battery.commanded_current_a)
_solar_power_w = _compile(pv.solar_power_w)
_mppt_loss_w = _compile(pv.mppt_loss_w)
_net_power_w = _compile(pv.net_power_w)
_state_of_charge = _compile(battery.state_of_charge)
_terminal_voltage_v = _compile(battery.terminal_voltage_v)
_filtered_current_with_gain = _compile(battery.filtered_current_with_gain)
_cv_loop_current_a = _compile(battery.cv_loop_current_a)
_cv_substeps = _compile(battery.cv_substeps)
_cv_step = _compile(battery.cv_step)


@dataclass(frozen=True)
class WingEnvironment:
    """Run-independent inputs at profile samples (docs/model.md §4.1, §4.3, §3).

    The wing irradiance of a run is ``f_dni · Î_bn + f_dhi · Î_dh`` with Î the run's adjusted
    clear-sky values times its cloud modifiers.
    """

    t_s: np.ndarray
    f_dni: np.ndarray
    f_dhi: np.ndarray
    dni_wm2: np.ndarray  # clear-sky beam normal, before the local adjustment
    dhi_wm2: np.ndarray
    t_air_c: np.ndarray  # air temperature at flight height
    airspeed_ms: np.ndarray
    prop_power_w: np.ndarray

    def block_means(self, n_sub: int) -> WingEnvironment:
        """Means over consecutive blocks of ``n_sub`` samples (the inputs of a coarser step)."""

        def mean(a: np.ndarray) -> np.ndarray:
            return a.reshape(-1, n_sub).mean(axis=1)

        return WingEnvironment(*(mean(getattr(self, f)) for f in self.__dataclass_fields__))


_environments: OrderedDict[tuple, tuple[WingEnvironment, WingEnvironment]] = OrderedDict()


def wing_environment(setup: MissionSetup, first_sample: int, stop_sample: int) -> WingEnvironment:
    """The run-independent inputs at profile samples ``first_sample … stop_sample − 1``."""
    sky = sky_along(setup, first_sample, stop_sample, setup.profile)
    samples = sky.samples
    f_dni, f_dhi = clearsky.wing_irradiance_factors(
        sky.sun_altitude_rad,
        sky.sun_azimuth_rad,
        samples["phi_rad"],
        samples["theta_rad"],
        samples["psi_rad"],
        setup.irradiance.albedo0,
        setup.irradiance.albedo_roughness,
    )
    t_air_c = setup.lapse_to_flight_c(sky.ground_air_c, samples["altitude_msl_m"])
    return WingEnvironment(
        t_s=sky.t_s,
        f_dni=np.asarray(f_dni, dtype=float),
        f_dhi=np.asarray(f_dhi, dtype=float),
        dni_wm2=np.asarray(sky.dni_wm2, dtype=float),
        dhi_wm2=np.asarray(sky.dhi_wm2, dtype=float),
        t_air_c=np.asarray(t_air_c, dtype=float),
        airspeed_ms=samples["airspeed_ms"],
        prop_power_w=samples["prop_power_w"],
    )


@dataclass
class BatchState:
    """The evolving state of a block of runs (docs/model.md §5: it, i*, the CC–CV integrator)."""

    extracted_ah: np.ndarray
    filtered_current_a: np.ndarray
    cv_integral_vs: np.ndarray
    voltage_v: np.ndarray
    soc: np.ndarray
    flight_time_s: np.ndarray  # NaN while flying
    battery_args: np.ndarray  # (runs, len(BATTERY_COLUMNS)): each run's BatteryParams.step_args()
    eta_ref: np.ndarray
    min_soc: np.ndarray  # lowest SOC so far
    min_soc_t_s: np.ndarray  # when it was reached
    full_charge_t_s: np.ndarray  # first time SOC ≥ soc_trace.FULL_CHARGE_SOC; NaN until then
    soc_bins: np.ndarray  # (runs, minutes of the last chunk): SOC bin at each whole minute, −1 when landed
    ledger: np.ndarray  # (runs, len(LEDGER_COLUMNS)): energy so far and the daily margins

    @property
    def flying(self) -> np.ndarray:
        return np.isnan(self.flight_time_s)


def initial_state(setup: MissionSetup, draws: RunDraws) -> BatchState:
    """Every run at take-off: SOC₀, filter and integrator at rest, voltage at rest (``battery.initial_state``)."""
    factors, inverse = np.unique(draws.battery_factor, return_inverse=True)
    packs = [setup.run_battery(float(f)) for f in factors]
    args = np.array([p.step_args() for p in packs])[inverse]
    start = np.array([battery.initial_state(p, setup.initial_soc) for p in packs])[inverse]
    n = draws.n_runs
    return BatchState(
        extracted_ah=start[:, 0].copy(),
        filtered_current_a=start[:, 1].copy(),
        cv_integral_vs=start[:, 2].copy(),
        voltage_v=start[:, 3].copy(),
        soc=np.full(n, setup.initial_soc),
        flight_time_s=np.full(n, np.nan),
        battery_args=np.ascontiguousarray(args),
        eta_ref=setup.pv.eta_ref * draws.pv_factor,
        min_soc=np.full(n, setup.initial_soc),
        min_soc_t_s=np.zeros(n),
        full_charge_t_s=np.full(n, 0.0 if setup.initial_soc >= soc_trace.FULL_CHARGE_SOC else np.nan),
        soc_bins=np.full((n, 0), -1, dtype=np.int16),
        ledger=initial_ledger(n),
    )


def initial_ledger(n_runs: int) -> np.ndarray:
    """The ledger at take-off: no energy yet, no margin yet (NaN)."""
    ledger = np.zeros((n_runs, len(LEDGER_COLUMNS)))
    ledger[:, [_EXCESS, _MARGIN]] = np.nan
    return ledger


@_compile
def _clear_of_cv(p_net_w, v_prev_v, integral_vs, v_max_v, eta_charge, kp_a_per_v, ki_a_per_vs):
    """Whether the CC–CV limiter (:func:`~simcore.battery.cccv_current_a`) passes the commanded
    current through unchanged in a step of net power ``p_net_w``, with a margin.

    It does when the pack discharges (the integrator holds), and when it charges below the CV
    limit: the PI current −K_p (V_max − V) − K_i ∫e dt is then below the command by a margin,
    ``kp · ((1 − CV_GUARD) V_max − V) > −i_cmd`` (the integral term, ≥ 0, only adds to it), the
    integrator holds (V < V_max) and its range limit K_i ∫e dt ≤ −i_cmd does not bind, with the
    margin ``ki · ∫e dt ≤ −i_cmd / 2`` (docs/model.md §5, §6).
    """
    i_cmd_a = _commanded_current_a(p_net_w, v_prev_v, eta_charge)
    if i_cmd_a >= 0.0:
        return True
    return (
        ki_a_per_vs * integral_vs <= -0.5 * i_cmd_a and kp_a_per_v * ((1.0 - CV_GUARD) * v_max_v - v_prev_v) > -i_cmd_a
    )


@_compile
def _cv_kink_w(v_prev_v, integral_vs, v_max_v, eta_charge, kp_a_per_v, ki_a_per_vs):
    """The net power P* [W] above which the charger's PI current takes over from the commanded current
    (:func:`~simcore.battery.cccv_current_a`; docs/model.md §6, "Steps across a kink"):
    P* = max(−i_PI, 0) V / η with i_PI = −(K_p (V_max − V) + K_i ∫e dt); 0 when the PI asks for no
    charge (the charger then holds 0 A)."""
    i_pi_a = -(kp_a_per_v * (v_max_v - v_prev_v) + ki_a_per_vs * integral_vs)
    return max(-i_pi_a, 0.0) * v_prev_v / eta_charge


@_compile
def _may_cross_kink(p_low_w, p_high_w, p_star_w):
    """Whether a net power between ``p_low_w`` and ``p_high_w`` may cross a kink of the limiter: charge
    in the range, and zero or the charger's kink ``p_star_w`` (:func:`_cv_kink_w`) inside it."""
    return p_high_w > 0.0 and (p_low_w < 0.0 or p_low_w < p_star_w < p_high_w)


@_compile
def _line_slope_w(p_net, p_last, n_last, p_next, n_next, n):
    """The change per energy step [W] of a step's net power taken linear through its ``n`` energy steps:
    the central difference from the last step's net power (``n_last`` steps long) to the next one's
    (``n_next`` steps; 0: none, then from the last one to this one's block mean ``p_net``)."""
    to_last = 0.5 * (n_last + n)
    if n_next > 0:
        return (p_next - p_last) / (to_last + 0.5 * (n + n_next))
    return (p_net - p_last) / to_last


@_compile
def _across_zero_w(p_low_w, p_high_w, eta_charge):
    """The net power [W] whose one step stores or draws the charge of a net power running linearly from
    ``p_low_w`` < 0 to ``p_high_w`` > 0 through the step, the command passing the limiter unchanged
    (docs/model.md §6, "Steps across a kink"): the discharging share f = −P_low / (P_high − P_low)
    draws (P_low / 2) / η, the rest stores (P_high / 2) η; their sum q is stored (q > 0, the net power
    q / η) or drawn (the net power q η)."""
    f = -p_low_w / (p_high_w - p_low_w)
    q = f * 0.5 * p_low_w / eta_charge + (1.0 - f) * 0.5 * p_high_w * eta_charge
    return q / eta_charge if q > 0.0 else q * eta_charge


@_compile
def _step_inputs(k, r, f_dni, f_dhi, t_air, airspeed, p_prop, blend):
    """(f_dni, f_dhi, T_air, V, P_P) of run ``r`` in step ``k``: the profile's, or in wind its nodes' blend.

    In still air (``blend`` None) the inputs are the profile's (1, steps) arrays. In wind ``blend``
    is (hour of each step, node index and weight (runs, hours, 4), turbulence power (runs, hours),
    stop time (runs), the nodes' inputs (nodes, steps, 5) in the order returned), and the
    turbulence's power is added to P_P (docs/model.md §4.6.8).
    """
    if blend is None:
        return f_dni[0, k], f_dhi[0, k], t_air[0, k], airspeed[0, k], p_prop[0, k]
    hour_of_step, node_index, node_weight, extra_w, inputs = blend[0], blend[1], blend[2], blend[3], blend[5]
    h = hour_of_step[k]
    fd = fh = ta = va = pp = 0.0
    for c in range(node_index.shape[2]):
        j = node_index[r, h, c]
        w = node_weight[r, h, c]
        fd += w * inputs[j, k, 0]
        fh += w * inputs[j, k, 1]
        ta += w * inputs[j, k, 2]
        va += w * inputs[j, k, 3]
        pp += w * inputs[j, k, 4]
    return fd, fh, ta, va, pp + extra_w[r, h]


@_compile
def _run_net_power_w(
    k, r, t_mid_s, f_dni, f_dhi, dni, dhi, t_air, airspeed, p_prop, k_dni, k_dhi, cloud_step_s, off_b, off_d,
    eta_ref, beta_ref, t_ref, eta_camber, area, mppt_a, mppt_b, mppt_c, p_sub, blend=None,
):  # fmt: skip
    """Net power at the battery of run ``r`` over step ``k`` of the given inputs [W] (docs/model.md §4.1, §4.2, §5),
    with the array output [W] under the run's clouds and under its clear sky, and the load [W] (propulsion,
    turbulence's share included, and subsystems)."""
    f_dni_k, f_dhi_k, t_air_k, airspeed_k, p_prop_k = _step_inputs(k, r, f_dni, f_dhi, t_air, airspeed, p_prop, blend)
    # Cloud modifiers interpolated from the cloud grid (docs/model.md §4.2).
    n_grid = k_dni.shape[1]
    x = t_mid_s[k] / cloud_step_s
    j = min(int(x), n_grid - 2)
    w = x - j
    kd = k_dni[r, j] + w * (k_dni[r, j + 1] - k_dni[r, j])
    kh = k_dhi[r, j] + w * (k_dhi[r, j + 1] - k_dhi[r, j])
    # Adjusted irradiance (clipped at 0) times the cloud modifiers, projected on the wing (§4.1).
    beam_clear = max(dni[k] + off_b[r], 0.0)
    diffuse_clear = max(dhi[k] + off_d[r], 0.0)
    beam = beam_clear * kd
    diffuse = diffuse_clear * kh
    irradiance = f_dni_k * beam + f_dhi_k * diffuse
    p_solar = _solar_power_w(irradiance, t_air_k, airspeed_k, area, eta_ref[r], beta_ref, t_ref, eta_camber)
    if kd == 1.0 and kh == 1.0:
        p_clear = p_solar  # no cloud in the step: the same irradiance, the same number
    else:
        irradiance_clear = f_dni_k * beam_clear + f_dhi_k * diffuse_clear
        p_clear = _solar_power_w(irradiance_clear, t_air_k, airspeed_k, area, eta_ref[r], beta_ref, t_ref, eta_camber)
    p_net = _net_power_w(p_solar, _mppt_loss_w(p_solar, mppt_a, mppt_b, mppt_c), p_prop_k, p_sub)
    return p_net, p_solar, p_clear, p_prop_k + p_sub


@_compile
def _settled(it_ah, i_star_a, integral_vs, v_prev_v, capacity_ah, e0_v, k_v_per_ah, a_v, b_per_ah, r_ohm,
             v_max_v, kp_a_per_v, ki_a_per_vs):  # fmt: skip
    """Whether a pack has settled at its charge limit, where the charger curtails any surplus
    (docs/model.md §6, "Hold steps of a settled pack").

    Settled: the filtered current and the integrator's current below ``HOLD_C_RATE`` · Q, and
    either the pack full (it = 0: no charging step can add charge) or, at the CV limit, both its
    rest voltage at the present charge and the last terminal voltage within ``HOLD_C_RATE`` · Q / K_p
    of V_max (the charger's proportional current below that as well).
    """
    i_eps_a = HOLD_C_RATE * capacity_ah
    if abs(i_star_a) > i_eps_a or ki_a_per_vs * abs(integral_vs) > i_eps_a:
        return False
    if it_ah == 0.0:
        return True
    v_rest_v = _terminal_voltage_v(it_ah, 0.0, 0.0, e0_v, k_v_per_ah, capacity_ah, a_v, b_per_ah, r_ohm)
    return kp_a_per_v * abs(v_max_v - v_rest_v) <= i_eps_a and kp_a_per_v * abs(v_max_v - v_prev_v) <= i_eps_a


@_compile
def _modifier_at(grid, r, t_s, cloud_step_s):
    """A run's cloud modifier at time ``t_s``, interpolated from its grid as :func:`_run_net_power_w` does."""
    n_grid = grid.shape[1]
    x = t_s / cloud_step_s
    j = min(int(x), n_grid - 2)
    w = x - j
    return grid[r, j] + w * (grid[r, j + 1] - grid[r, j])


@_compile
def _least_modifier(grid, r, t0_s, t1_s, cloud_step_s):
    """The least cloud modifier of a run from ``t0_s`` to ``t1_s``: at an end or a grid node between
    (the interpolation is linear between nodes)."""
    least = min(_modifier_at(grid, r, t0_s, cloud_step_s), _modifier_at(grid, r, t1_s, cloud_step_s))
    j = int(t0_s / cloud_step_s) + 1
    while j * cloud_step_s < t1_s and j < grid.shape[1]:
        least = min(least, grid[r, j])
        j += 1
    return least


@_compile
def _least_net_power_w(
    kh, r, t0_s, t1_s, bounds, k_dni, k_dhi, cloud_step_s, off_b, off_d,
    eta_ref, beta_ref, t_ref, eta_camber, area, mppt_a, mppt_b, mppt_c, p_sub,
):  # fmt: skip
    """A lower bound of the net power of run ``r`` in every step of hold block ``kh`` [W]
    (docs/model.md §6, "Hold steps of a settled pack"): the array output at the least irradiance
    (the least wing factors, clear sky and cloud modifiers of the block), the highest air
    temperature and the least airspeed, less its MPPT loss, the highest P_P and P_sub."""
    kd = _least_modifier(k_dni, r, t0_s, t1_s, cloud_step_s)
    kh_ = _least_modifier(k_dhi, r, t0_s, t1_s, cloud_step_s)
    beam = max(bounds[2, kh] + off_b[r], 0.0) * kd
    diffuse = max(bounds[3, kh] + off_d[r], 0.0) * kh_
    irradiance = bounds[0, kh] * beam + bounds[1, kh] * diffuse
    p_solar = _solar_power_w(irradiance, bounds[4, kh], bounds[5, kh], area, eta_ref[r], beta_ref, t_ref, eta_camber)
    return _net_power_w(p_solar, _mppt_loss_w(p_solar, mppt_a, mppt_b, mppt_c), bounds[6, kh], p_sub)


@_compile(parallel=True)
def _advance(
    t_start_s, dt_s, t_mid_s, f_dni, f_dhi, dni, dhi, t_air, airspeed, p_prop,
    n_long, t_mid_long, f_dni_long, f_dhi_long, dni_long, dhi_long, t_air_long, airspeed_long, p_prop_long,
    n_hold, t_mid_hold, f_dni_hold, f_dhi_hold, dni_hold, dhi_hold, t_air_hold, airspeed_hold, p_prop_hold, bounds,
    k_dni, k_dhi, cloud_step_s, off_b, off_d,
    eta_ref, beta_ref, t_ref, eta_camber, area, mppt_a, mppt_b, mppt_c, p_sub, batt, soc_min,
    it, istar, integ, volt, soc, flight_time,
    record_slot, soc_bins, min_soc, min_soc_t, full_t, full_soc, n_bins, ledger, n_fine=1, blend=None,
    blend_long=None, cv_steps=False,
):  # fmt: skip
    """The per-run recursion of :func:`advance`, parallel over runs (docs/model.md §4.1, §4.2, §5, §6, §7).

    ``batt`` is the (runs, len(BATTERY_COLUMNS)) battery table; the state arrays ``it`` … ``soc``
    and ``flight_time`` are updated in place. After step ``k`` a run still flying writes its SOC bin
    to ``soc_bins[r, record_slot[k]]`` when that slot is ≥ 0 (a whole minute ends in the step);
    ``min_soc``, ``min_soc_t`` and ``full_t`` follow the run's lowest SOC and its first full charge;
    ``ledger`` (LEDGER_COLUMNS) its energy and daily margins (:func:`_keep_ledger`).

    The ``*_long`` inputs are the means over ``n_long`` steps (0: none). At a step index that is a
    multiple of ``n_long`` a run takes one long step of ``n_long · dt_s`` instead of ``n_long`` steps
    when the charger's CV limit cannot act in it (:func:`_clear_of_cv`) and its net power, within its
    change from the last step, crosses no kink of the limiter (zero, :func:`_cv_kink_w`); otherwise
    steps of ``dt_s``. A step of ``dt_s`` whose net power, linear through it from the last step's to
    the next one's, crosses zero clear of CV takes the net power of :func:`_across_zero_w`; one that
    may meet the charger is taken as ``n_fine`` substeps of the line (``n_fine`` 1: no kink is
    resolved, the block means alone).
    The ``*_hold`` inputs are the means over ``n_hold`` steps (0: none) and ``bounds`` their least-power
    bounds (:func:`hold_bounds`): in still air, at a step index that is a multiple of ``n_hold``, a
    settled pack (:func:`_settled`) whose least net power in the block charges it beyond the settled
    current takes one hold step of ``n_hold · dt_s``, in which the charger curtails the whole surplus.
    A run not settled whose charger's PI is in control at both ends of such a block, asking for at most
    half the least charge commanded (``CV_STEP_MARGIN``), takes it as one CV step of the closed loop
    (:func:`~simcore.battery.cv_step`, ``cv_steps``; docs/model.md §6, "CV steps").

    In wind, ``blend`` and ``blend_long`` (:func:`_step_inputs`) blend each run's wind nodes, and a
    run whose pattern becomes unflyable lands at its stop time (docs/model.md §4.6.8).
    """
    n_steps = dni.size
    for r in numba.prange(off_b.size):
        if not np.isnan(flight_time[r]):
            continue
        it_r, istar_r, integ_r, v_r, soc_r = it[r], istar[r], integ[r], volt[r], soc[r]
        # The run's pack (docs/model.md §5), named as the parameters of battery.battery_step.
        capacity_ah, e0_v, k_v_per_ah = batt[r, _CAPACITY], batt[r, _E0], batt[r, _K]
        a_v, b_per_ah, r_ohm = batt[r, _A], batt[r, _B], batt[r, _R]
        v_max_v, eta_charge, t_filter_s = batt[r, _V_MAX], batt[r, _ETA_CHARGE], batt[r, _T_FILTER]
        ageing, kp_a_per_v, ki_a_per_vs = batt[r, _AGEING], batt[r, _KP], batt[r, _KI]
        # The filter's gain over each step size, once per run (battery.filter_gain: the same numbers).
        gain_1 = _filter_gain(1 * dt_s, t_filter_s)
        gain_long = _filter_gain(max(n_long, 1) * dt_s, t_filter_s)
        gain_hold = _filter_gain(max(n_hold, 1) * dt_s, t_filter_s)
        gain_fine = _filter_gain(dt_s / n_fine, t_filter_s)
        # Runge-Kutta substeps of a CV step of n_hold steps (0: none; docs/model.md §6, "CV steps").
        n_cv = 0
        if cv_steps and n_hold > 1:
            n_cv = _cv_substeps(n_hold * dt_s, k_v_per_ah, r_ohm, t_filter_s, kp_a_per_v, ki_a_per_vs)
            if n_cv > n_hold:
                n_cv = 0
        # The net power of the last step taken and its length in steps (0: none yet in this chunk).
        p_last, n_last = 0.0, 0
        k = 0
        while k < n_steps:
            if blend is not None:
                stop_s = blend[4][r]
                if t_start_s + k * dt_s >= stop_s:
                    flight_time[r] = stop_s
                    break
            n = 1
            hold = False
            cv = False
            cv_state = (0.0, 0.0, 0.0, 0.0, 0.0)
            p_net, p_solar, p_clear, p_load, sun_up, p_step = 0.0, 0.0, 0.0, 0.0, False, 0.0
            if blend is None and n_hold > 1 and k % n_hold == 0:
                settled = _settled(
                    it_r, istar_r, integ_r, v_r, capacity_ah, e0_v, k_v_per_ah, a_v, b_per_ah, r_ohm,
                    v_max_v, kp_a_per_v, ki_a_per_vs,
                )  # fmt: skip
                i_cv = 0.0
                if not settled and n_cv > 0:
                    # The PI's current with its loop closed: a CV step only where it asks for a charge.
                    i_cv = min(
                        _cv_loop_current_a(
                            it_r, istar_r, integ_r, e0_v, k_v_per_ah, capacity_ah, a_v, b_per_ah, r_ohm, v_max_v,
                            kp_a_per_v, ki_a_per_vs,
                        )[0],
                        0.0,
                    )  # fmt: skip
                if settled or i_cv < 0.0:
                    kh = k // n_hold
                    t0_s = t_start_s + k * dt_s
                    p_least = _least_net_power_w(
                        kh, r, t0_s, t0_s + n_hold * dt_s, bounds, k_dni, k_dhi, cloud_step_s, off_b, off_d,
                        eta_ref, beta_ref, t_ref, eta_camber, area, mppt_a, mppt_b, mppt_c, p_sub,
                    )  # fmt: skip
                    # The least charge commanded in the block, at the highest voltage the charger may see [A].
                    i_least = -max(p_least, 0.0) * eta_charge / max(v_r, v_max_v)
                    if settled:
                        hold = p_least * eta_charge > 2.0 * HOLD_C_RATE * capacity_ah * v_r
                    elif i_least < CV_STEP_MARGIN * i_cv:
                        cv_state = _cv_step(
                            it_r, istar_r, integ_r, n_hold * dt_s, n_cv, capacity_ah, e0_v, k_v_per_ah, a_v,
                            b_per_ah, r_ohm, v_max_v, t_filter_s, kp_a_per_v, ki_a_per_vs,
                        )  # fmt: skip
                        # The PI stayed in control to the end: charging by at most 1 / CV_STEP_MARGIN of
                        # the least command, its integrator within its range, the pack not full.
                        cv = (
                            i_least < CV_STEP_MARGIN * cv_state[4] < 0.0
                            and cv_state[0] > 0.0
                            and 0.0 <= ki_a_per_vs * cv_state[2] <= -i_least
                        )
                    if hold or cv:
                        p_net, p_solar, p_clear, p_load = _run_net_power_w(
                            kh, r, t_mid_hold, f_dni_hold, f_dhi_hold, dni_hold, dhi_hold, t_air_hold,
                            airspeed_hold, p_prop_hold, k_dni, k_dhi, cloud_step_s, off_b, off_d,
                            eta_ref, beta_ref, t_ref, eta_camber, area, mppt_a, mppt_b, mppt_c, p_sub,
                        )  # fmt: skip
                        n, sun_up = n_hold, True
            # A hold or CV step takes the whole block; any other step is chosen below.
            block_step = hold or cv
            if not block_step and n_long > 1 and k % n_long == 0:
                kl = k // n_long
                p_net, p_solar, p_clear, p_load_long = _run_net_power_w(
                    kl, r, t_mid_long, f_dni_long, f_dhi_long, dni_long, dhi_long, t_air_long,
                    airspeed_long, p_prop_long, k_dni, k_dhi, cloud_step_s, off_b, off_d,
                    eta_ref, beta_ref, t_ref, eta_camber, area, mppt_a, mppt_b, mppt_c, p_sub, blend_long,
                )  # fmt: skip
                # Taken when clear of CV and its net power, within its change from the last step, crosses no kink.
                reach = abs(p_net - p_last) if n_last > 0 and n_fine > 1 else 0.0
                p_star = _cv_kink_w(v_r, integ_r, v_max_v, eta_charge, kp_a_per_v, ki_a_per_vs)
                if _clear_of_cv(
                    p_net, v_r, integ_r, v_max_v, eta_charge, kp_a_per_v, ki_a_per_vs
                ) and not _may_cross_kink(p_net - reach, p_net + reach, p_star):  # fmt: skip
                    n, p_step = n_long, p_net
                    p_load, sun_up = p_load_long, dhi_long[kl] > 0.0
            if not block_step and n == 1:
                p_net, p_solar, p_clear, p_load = _run_net_power_w(
                    k, r, t_mid_s, f_dni, f_dhi, dni, dhi, t_air, airspeed, p_prop, k_dni, k_dhi, cloud_step_s,
                    off_b, off_d, eta_ref, beta_ref, t_ref, eta_camber, area, mppt_a, mppt_b, mppt_c, p_sub, blend,
                )  # fmt: skip
                sun_up = dhi[k] > 0.0
                p_step = p_net
            # A step of dt_s across a kink: its net power linear through it, from the last step's to
            # the next one's (docs/model.md §6, "Steps across a kink").
            slope = 0.0
            if n == 1 and not block_step and n_last > 0 and n_fine > 1:
                reach = abs(p_net - p_last)
                p_star = _cv_kink_w(v_r, integ_r, v_max_v, eta_charge, kp_a_per_v, ki_a_per_vs)
                if _may_cross_kink(p_net - reach, p_net + reach, p_star):
                    n_next = 1 if k + 1 < n_steps else 0
                    p_next = 0.0
                    if n_next:
                        p_next = _run_net_power_w(
                            k + 1, r, t_mid_s, f_dni, f_dhi, dni, dhi, t_air, airspeed, p_prop, k_dni, k_dhi,
                            cloud_step_s, off_b, off_d, eta_ref, beta_ref, t_ref, eta_camber, area, mppt_a, mppt_b,
                            mppt_c, p_sub, blend,
                        )[0]  # fmt: skip
                    line = _line_slope_w(p_net, p_last, n_last, p_next, n_next, 1)
                    low, high = p_net - 0.5 * abs(line), p_net + 0.5 * abs(line)
                    if _may_cross_kink(low, high, p_star):
                        if low < p_star < high or not _clear_of_cv(
                            high, v_r, integ_r, v_max_v, eta_charge, kp_a_per_v, ki_a_per_vs
                        ):
                            slope = line  # the charger may act within it: substeps of the line
                        else:
                            p_step = _across_zero_w(low, high, eta_charge)  # across zero alone
            p_last, n_last = p_net, n
            if hold:
                # The charger curtails the whole surplus: no current, the filter relaxes exactly (§5).
                i_r = 0.0
                istar_r = _filtered_current_with_gain(istar_r, 0.0, gain_hold, t_filter_s)
                v_r = _terminal_voltage_v(it_r, istar_r, 0.0, e0_v, k_v_per_ah, capacity_ah, a_v, b_per_ah, r_ohm)
                p_battery = 0.0
            elif cv:
                # The PI in control throughout: the closed loop's own step (docs/model.md §6, "CV steps").
                it_r, istar_r, integ_r, v_r, i_r = cv_state
                p_battery = v_r * i_r
            elif slope != 0.0:
                # n_fine substeps of the net power, linear through the step at its block mean.
                p_battery = 0.0
                for j in range(n_fine):
                    it_r, istar_r, integ_r, v_r, i_r = _battery_step(
                        it_r, istar_r, integ_r, v_r, p_net + slope * ((j + 0.5) / n_fine - 0.5), dt_s / n_fine,
                        capacity_ah, e0_v, k_v_per_ah, a_v, b_per_ah, r_ohm,
                        v_max_v, eta_charge, t_filter_s, ageing, kp_a_per_v, ki_a_per_vs, gain_fine,
                    )  # fmt: skip
                    p_battery += v_r * i_r / n_fine
            else:
                it_r, istar_r, integ_r, v_r, i_r = _battery_step(
                    it_r, istar_r, integ_r, v_r, p_step, n * dt_s,
                    capacity_ah, e0_v, k_v_per_ah, a_v, b_per_ah, r_ohm,
                    v_max_v, eta_charge, t_filter_s, ageing, kp_a_per_v, ki_a_per_vs,
                    gain_1 if n == 1 else gain_long,
                )  # fmt: skip
                p_battery = v_r * i_r
            soc_new = _state_of_charge(it_r, capacity_ah, ageing)
            if soc_new <= soc_min:
                frac = (soc_r - soc_min) / (soc_r - soc_new) if soc_r > soc_new else 1.0
                flight_time[r] = t_start_s + (k + frac * n) * dt_s
                min_soc[r], min_soc_t[r] = soc_min, flight_time[r]
                _keep_ledger(ledger, r, frac * n * dt_s, p_solar, p_clear, p_load, 0.0, sun_up, False, it_r)
                soc_r = soc_new
                break
            # The share of the step at full charge: all or nothing, but for a CV step through it, in which the
            # SOC rises steadily (the crossing linearly interpolated).
            full = 1.0 if soc_new >= full_soc else 0.0
            if cv and soc_r < full_soc <= soc_new:
                full = (soc_new - full_soc) / (soc_new - soc_r)
            _keep_ledger(
                ledger, r, n * dt_s, p_solar, p_clear, p_load, p_battery, sun_up, p_net >= 0.0, it_r,
                full, (1.0 - soc_min) * capacity_ah * ageing,
                e0_v, k_v_per_ah, capacity_ah, a_v, b_per_ah, r_ohm,
            )  # fmt: skip
            soc_r = soc_new
            k += n
            if soc_r < min_soc[r]:
                min_soc[r], min_soc_t[r] = soc_r, t_start_s + k * dt_s
            if soc_r >= full_soc and np.isnan(full_t[r]):
                full_t[r] = t_start_s + k * dt_s - (full * n * dt_s if full < 1.0 else 0.0)
            if record_slot[k - 1] >= 0:
                soc_bins[r, record_slot[k - 1]] = min(max(int(soc_r * n_bins), 0), n_bins - 1)
        it[r], istar[r], integ[r], volt[r], soc[r] = it_r, istar_r, integ_r, v_r, soc_r


@_compile
def _keep_ledger(
    ledger, r, dt_s, p_solar, p_clear, p_load, p_battery, sun_up, balanced, it_ah,
    full=0.0, it_floor_ah=0.0, e0_v=0.0, k_v_per_ah=0.0, capacity_ah=1.0, a_v=0.0, b_per_ah=0.0, r_ohm=0.0,
):  # fmt: skip
    """Add one step of run ``r`` to its ledger (docs/model.md §7, "Energy" and "Margins of perpetual flight").

    Energy: the array output under the clouds and under the clear sky, and the load (propulsion
    and subsystems), over the step. Margins (Oettershagen et al. 2016, 2017): a sun-down step adds
    the battery energy it draws to the night's and starts the wait for the morning; the first
    daylight step at which the net power no longer discharges the pack (the energy balance point)
    ends it with the excess time — the energy left above SOC_min over the night's mean power. That
    energy is the charge left times the settled discharge voltage at its middle and the night's
    mean current (the midpoint rule on the discharge curve). The time at full charge of a day's
    daylight steps (``full``: the share of this step at full charge) is its charge margin, taken at the
    first sun-down step after the day.
    """
    h = dt_s / _SECONDS_PER_HOUR
    ledger[r, _PV] += p_solar * h
    ledger[r, _PV_CLEAR] += p_clear * h
    ledger[r, _CONSUMED] += p_load * h
    if not sun_up:
        if ledger[r, _DAY_FLOWN] > 0.0:
            ledger[r, _MARGIN] = _smaller(ledger[r, _MARGIN], ledger[r, _DAY_FULL] / _SECONDS_PER_HOUR)
            ledger[r, _DAY_FULL], ledger[r, _DAY_FLOWN] = 0.0, 0.0
        ledger[r, _NIGHT_WH] += p_battery * h
        ledger[r, _NIGHT_S] += dt_s
        ledger[r, _WAITING] = 1.0
        return
    ledger[r, _DAY_FLOWN] = 1.0
    ledger[r, _DAY_FULL] += full * dt_s
    if ledger[r, _WAITING] > 0.0 and balanced and ledger[r, _NIGHT_WH] > 0.0:
        night_w = ledger[r, _NIGHT_WH] / (ledger[r, _NIGHT_S] / _SECONDS_PER_HOUR)
        left_ah = max(it_floor_ah - it_ah, 0.0)
        it_mid = it_ah + 0.5 * left_ah
        # The night's mean current, from its power at the rest voltage, on the settled curve (i* = i).
        i_night = night_w / _terminal_voltage_v(it_mid, 0.0, 0.0, e0_v, k_v_per_ah, capacity_ah, a_v, b_per_ah, r_ohm)
        v_mid = _terminal_voltage_v(it_mid, i_night, i_night, e0_v, k_v_per_ah, capacity_ah, a_v, b_per_ah, r_ohm)
        ledger[r, _EXCESS] = _smaller(ledger[r, _EXCESS], left_ah * v_mid / night_w)
        ledger[r, _NIGHT_WH], ledger[r, _NIGHT_S], ledger[r, _WAITING] = 0.0, 0.0, 0.0


@_compile
def _smaller(current, value):
    """The smaller of a running minimum (NaN: none yet) and a new value."""
    return value if np.isnan(current) else min(current, value)


def sun_is_down(setup: MissionSetup, t_start_s: float, t_stop_s: float) -> bool:
    """Whether the sun stays below −``NIGHT_MARGIN_DEG`` from ``t_start_s`` to ``t_stop_s`` (docs/model.md §4.1)."""
    t_s = np.append(np.arange(t_start_s, t_stop_s, _NIGHT_CHECK_S), t_stop_s)
    altitude_rad, _ = setup.solar_position(t_s, setup.latitude_deg)
    return bool(np.max(altitude_rad) < np.radians(-NIGHT_MARGIN_DEG))


def night_environment(setup: MissionSetup, first_sample: int, stop_sample: int) -> WingEnvironment:
    """:func:`wing_environment` when the sun is down: no irradiance, so no sun, sky or temperature to compute."""
    samples = setup.profile.window(first_sample, stop_sample)
    zeros = np.zeros(stop_sample - first_sample)
    return WingEnvironment(
        t_s=np.arange(first_sample, stop_sample) * setup.profile.dt_s,
        f_dni=zeros,
        f_dhi=zeros,
        dni_wm2=zeros,
        dhi_wm2=zeros,
        t_air_c=zeros,
        airspeed_ms=samples["airspeed_ms"],
        prop_power_w=samples["prop_power_w"],
    )


def chunk_environment(
    setup: MissionSetup,
    environment: Callable[[MissionSetup, int, int], WingEnvironment],
    first: int,
    n_steps: int,
    n_sub: int,
    n_long: int,
    n_hold: int = 0,
) -> tuple[WingEnvironment, WingEnvironment, WingEnvironment | None, np.ndarray | None]:
    """The step means of a chunk's run-independent inputs, those of its long steps (the same without),
    and those of its hold steps with their bounds (:func:`hold_bounds`; None without).

    They depend on the flight alone, so batches of one :attr:`~simcore.mission_setup.MissionSetup.flight_key`
    (designs flown on the same profile, sky and clock) share them: the last :data:`ENVIRONMENT_MEMO_SIZE`
    chunks are kept.
    """
    key = (setup.flight_key, environment.__name__, first, n_steps, n_sub, n_long, n_hold)
    if setup.flight_key is not None and key in _environments:
        _environments.move_to_end(key)
        return _environments[key]
    env = environment(setup, first, first + n_steps * n_sub).block_means(n_sub)
    hold = (env.block_means(n_hold), hold_bounds(env, n_hold)) if n_hold else (None, None)
    means = (env, env.block_means(n_long) if n_long else env, *hold)
    if setup.flight_key is not None:
        _environments[key] = means
        while len(_environments) > ENVIRONMENT_MEMO_SIZE:
            _environments.popitem(last=False)
    return means


def hold_bounds(env: WingEnvironment, n_hold: int) -> np.ndarray:
    """Per block of ``n_hold`` steps, the bounds of its steps' inputs that give the least net power
    (docs/model.md §6, "Hold steps of a settled pack"): rows (f_dni, f_dhi, DNI, DHI) at their least,
    the air temperature at its highest, the airspeed at its least and P_P at its highest."""

    def blocks(a: np.ndarray) -> np.ndarray:
        return a.reshape(-1, n_hold)

    return np.ascontiguousarray(
        np.stack(
            [
                blocks(env.f_dni).min(axis=1),
                blocks(env.f_dhi).min(axis=1),
                blocks(env.dni_wm2).min(axis=1),
                blocks(env.dhi_wm2).min(axis=1),
                blocks(env.t_air_c).max(axis=1),
                blocks(env.airspeed_ms).min(axis=1),
                blocks(env.prop_power_w).max(axis=1),
            ]
        )
    )


def minute_slots(t_start_s: float, dt_s: float, n_steps: int) -> tuple[int, np.ndarray]:
    """The first whole minute ending in a chunk and, per step, the slot of the minute it ends (−1: none).

    Minute m (mission time 60 m s) is recorded after the step in which it ends; slot = m − first.
    """
    end_minute = np.floor((t_start_s + dt_s * np.arange(1, n_steps + 1)) / 60.0 + 1e-9).astype(np.int64)
    before = np.concatenate(([np.floor(t_start_s / 60.0 + 1e-9)], end_minute[:-1])).astype(np.int64)
    first = int(before[0]) + 1
    return first, np.where(end_minute > before, end_minute - first, -1).astype(np.int64)


def advance(
    setup: MissionSetup,
    draws: RunDraws,
    state: BatchState,
    t_start_s: float,
    t_stop_s: float,
    energy_step_s: float = ENERGY_STEP_S,
    night_step_s: float | None = NIGHT_STEP_S,
    clear_step_s: float | None = CLEAR_STEP_S,
    hold_step_s: float | None = HOLD_STEP_S,
    resolve_kinks: bool = True,
    cv_steps: bool = True,
) -> int:
    """Advance every still-flying run of ``state`` from ``t_start_s`` to ``t_stop_s`` in place.

    ``night_step_s`` (None: never) is the step while the sun is down (:func:`sun_is_down`), used when
    it is a multiple of ``energy_step_s`` that divides the chunk; ``clear_step_s`` (None: never) is
    the step of a run clear of the CV limit in daylight (:func:`_clear_of_cv`), used when it is a
    multiple of ``energy_step_s`` that divides a minute; ``hold_step_s`` (None: never) is the step of a
    settled pack whose charger curtails the whole surplus (:func:`_settled`), in still air, on the same
    conditions. ``resolve_kinks`` (False: the block means alone, as before) takes the steps whose net power
    crosses a kink of the limiter as described in the module docstring; ``cv_steps`` (False: none) lets a
    pack whose charger's PI is in control take a hold step's length as one step of the closed loop.
    Returns the first whole minute ending in the chunk; ``state.soc_bins`` then holds the SOC bins of that
    minute and the following.
    """
    dt_profile = setup.profile.dt_s
    n_sub = whole_multiple(energy_step_s, dt_profile)
    if not n_sub:
        raise ValueError(f"energy_step_s must be a multiple of the profile step {dt_profile} s")
    first = int(round(t_start_s / dt_profile))
    environment = wing_environment
    n_long = _long_step(clear_step_s, energy_step_s, t_start_s)
    n_hold = _long_step(hold_step_s, energy_step_s, t_start_s) if draws.wind is None else 0
    if night_step_s is not None and night_step_s > energy_step_s:
        night_sub = whole_multiple(night_step_s, dt_profile)
        whole = night_sub is not None and (whole_multiple(t_stop_s - t_start_s, night_step_s) or 0) >= 1
        if whole and sun_is_down(setup, t_start_s, t_stop_s):
            energy_step_s, n_sub, environment, n_long, n_hold = night_step_s, night_sub, night_environment, 0, 0
    n_steps = int(round((t_stop_s - t_start_s) / energy_step_s))
    if n_long and n_steps % n_long:
        n_long = 0
    if n_hold and n_steps % n_hold:
        n_hold = 0
    blend = blend_long = None
    hold, bounds = None, _NO_BOUNDS
    if draws.wind is not None:
        # In wind every node has its inputs and each run blends its own (docs/model.md §4.6.8); a
        # wind all runs share is blended once, before the kernel.
        wind = draws.wind
        hour = setup.wind.hours.hour_at(t_start_s + (np.arange(n_steps) + 0.5) * energy_step_s).astype(np.int64)
        used = wind_inputs.nodes_in_use(wind, hour, state.flying)
        night = environment is night_environment
        env = wind_inputs.node_environment(setup, wind, used, first, first + n_steps * n_sub, night)
        env = env.block_means(n_sub)
        if wind.shared:
            env = wind_inputs.blended(env, wind, hour)
        long = env.block_means(n_long) if n_long else env
        blend = _wind_blend(wind, hour, state.soc.size, env)
        if n_long:
            blend_long = _wind_blend(wind, hour[::n_long], state.soc.size, long)
    else:
        still, still_long, still_hold, still_bounds = chunk_environment(
            setup, environment, first, n_steps, n_sub, n_long, n_hold
        )
        env, long = _one_node(still), _one_node(still_long)
        if n_hold:
            hold, bounds = _one_node(still_hold), still_bounds
    if hold is None:
        hold = long
    first_minute, record_slot = minute_slots(t_start_s, energy_step_s, n_steps)
    state.soc_bins = np.full((state.soc.size, int(record_slot.max(initial=-1)) + 1), -1, dtype=np.int16)
    p = setup.pv
    numba.set_num_threads(kernel_threads())
    _advance(
        t_start_s, energy_step_s, env.t_s, env.f_dni, env.f_dhi, env.dni_wm2, env.dhi_wm2, env.t_air_c,
        env.airspeed_ms, env.prop_power_w,
        n_long, long.t_s, long.f_dni, long.f_dhi, long.dni_wm2, long.dhi_wm2, long.t_air_c,
        long.airspeed_ms, long.prop_power_w,
        n_hold, hold.t_s, hold.f_dni, hold.f_dhi, hold.dni_wm2, hold.dhi_wm2, hold.t_air_c,
        hold.airspeed_ms, hold.prop_power_w, bounds,
        draws.k_dni, draws.k_dhi, draws.cloud_step_s, draws.offset_dni_wm2, draws.offset_dhi_wm2,
        state.eta_ref, p.beta_ref_per_k, p.t_ref_c, p.eta_camber, setup.pv_area_m2,
        p.mppt_a_w, p.mppt_b, p.mppt_c_per_w, setup.subsystem_power_w, state.battery_args, setup.min_soc,
        state.extracted_ah, state.filtered_current_a, state.cv_integral_vs, state.voltage_v, state.soc,
        state.flight_time_s,
        record_slot, state.soc_bins, state.min_soc, state.min_soc_t_s, state.full_charge_t_s,
        soc_trace.FULL_CHARGE_SOC, soc_trace.N_SOC_BINS, state.ledger, n_sub if resolve_kinks else 1, blend, blend_long,
        cv_steps,
    )  # fmt: skip
    return first_minute


def _long_step(step_s: float | None, energy_step_s: float, t_start_s: float) -> int:
    """Energy steps in one long step of ``step_s`` (0: none): a multiple of ``energy_step_s`` that divides a
    minute, in a chunk that starts on a whole minute (so that the steps end on the SOC trace's minutes)."""
    if step_s is None or step_s <= energy_step_s:
        return 0
    if whole_multiple(60.0, step_s) is None or whole_multiple(t_start_s, 60.0) is None:
        return 0
    return whole_multiple(step_s, energy_step_s) or 0


#: The hold bounds of a chunk without hold steps (the kernel reads none).
_NO_BOUNDS = np.zeros((7, 1))


def _one_node(env: WingEnvironment) -> wind_inputs.NodeEnvironment:
    """The still-air inputs as the kernel reads them: one node."""
    return wind_inputs.NodeEnvironment(
        env.t_s, env.f_dni[None], env.f_dhi[None], env.dni_wm2, env.dhi_wm2, env.t_air_c[None],
        env.airspeed_ms[None], env.prop_power_w[None],
    )  # fmt: skip


def _wind_blend(wind: wind_inputs.WindDraws, hour: np.ndarray, n_runs: int, env: wind_inputs.NodeEnvironment):
    """The ``blend`` of :func:`_step_inputs` for steps in ``hour``: each run's nodes, or the one pre-blended node."""
    inputs = np.ascontiguousarray(
        np.stack([env.f_dni, env.f_dhi, env.t_air_c, env.airspeed_ms, env.prop_power_w], axis=-1)
    )
    if wind.shared:
        return np.zeros(hour.size, dtype=np.int64), *_one_blend(n_runs), wind.stop_s, inputs
    return hour, wind.index, wind.weight, wind.extra_power_w, wind.stop_s, inputs


@functools.lru_cache(maxsize=4)
def _one_blend(n_runs: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every run on node 0 with weight 1 and no power added: the blend of a pre-blended wind."""
    return np.zeros((n_runs, 1, 1), dtype=np.int64), np.ones((n_runs, 1, 1)), np.zeros((n_runs, 1))


def whole_multiple(value: float, unit: float) -> int | None:
    """``value / unit`` when it is a whole number (to 1e-9), else None (the engines' step checks)."""
    n = round(value / unit)
    return int(n) if abs(n * unit - value) < 1e-9 else None
