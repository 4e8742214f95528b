"""The Li-ion battery: Tremblay's model, the filtered current, and the CC–CV charge management.

docs/model.md §5. Current is positive when discharging (the Simulink convention); ``it`` is the
extracted charge Q_ex [Ah]. The voltage model is Tremblay & Dessaint (2009), "Experimental
validation of a battery dynamic model for EV applications", World Electric Vehicle Journal 3,
with a first-order filter H(s) = 1/(T s + 1) giving the current i* of the polarisation terms.

One energy step (:func:`battery_step`) breaks the algebraic V–i loop with the terminal voltage of
the *previous* step: the charger and the power-to-current conversion see V_{k−1}, the new state
gives V_k. This one-step lag at the energy step is the choice of every engine (the reference and
the fast Monte Carlo engine call the same function), so their flight times agree step for step.

The CV phase cannot always hold V_max exactly: near full, the charge-branch polarisation
K Q/(it + 0.1 Q) (about nine times R_b) acts on the filtered current, which keeps moving for
tens of seconds after the charger has cut the current. When the current reverses from discharge
to charge close to full charge, the voltage therefore rises above V_max before it settles (by
about 70 mV for a 60 W surplus right after a 5 A discharge at SOC 0.99); no feedback on the
terminal voltage can prevent it.

The per-step functions are scalar and written with plain arithmetic so that the engines can call
them from Python or compile them with ``numba.njit``; ``register_jitable`` also lets other
jit-compiled functions (and :func:`battery_step` itself) call them.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from numba.extending import register_jitable

from simcore.data import load_record

#: Seconds per hour, for the charge integral it = ∫ i dt / 3600 [s h-1].
SECONDS_PER_HOUR = 3600.0
#: Fraction of the capacity in the denominator of Tremblay's charge polarisation term (0.1 Q) [-].
CHARGE_POLARISATION_OFFSET = 0.1


@dataclass(frozen=True)
class BatteryParams:
    """A battery pack: Tremblay parameters, charger and state-of-charge definition (docs/model.md §5).

    Attributes
    ----------
    capacity_ah : float
        Maximum capacity Q [Ah].
    e0_v : float
        Battery constant voltage E₀ [V].
    k_v_per_ah : float
        Polarisation constant K [V Ah-1].
    a_v : float
        Exponential-zone amplitude A [V].
    b_per_ah : float
        Exponential-zone inverse time constant B [Ah-1].
    r_ohm : float
        Internal resistance R_b [Ω].
    v_max_v : float
        Charge voltage limit of the CV phase V_max [V].
    eta_charge : float
        Charge/discharge efficiency η_ch of the power conversion [-].
    t_filter_s : float
        Time constant T_batt of the current filter [s].
    ageing : float
        Ageing factor λ_batt: the usable capacity is Q λ_batt [-].
    kp_a_per_v : float
        Proportional gain K_p of the CV controller [A V-1].
    ki_a_per_vs : float
        Integral gain K_i of the CV controller [A V-1 s-1].
    """

    capacity_ah: float
    e0_v: float
    k_v_per_ah: float
    a_v: float
    b_per_ah: float
    r_ohm: float
    v_max_v: float
    eta_charge: float
    t_filter_s: float
    ageing: float
    kp_a_per_v: float
    ki_a_per_vs: float

    def __post_init__(self) -> None:
        positive = ("capacity_ah", "e0_v", "k_v_per_ah", "b_per_ah", "v_max_v", "ageing")
        for name in positive:
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        for name in ("a_v", "r_ohm", "t_filter_s", "kp_a_per_v", "ki_a_per_vs"):
            if getattr(self, name) < 0.0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        if not 0.0 < self.eta_charge <= 1.0:
            raise ValueError(f"eta_charge must be in (0, 1], got {self.eta_charge}")

    def scaled(self, factor: float) -> BatteryParams:
        """The pack of ``factor`` such packs in parallel: Q × α; B, K, R_b ÷ α (docs/model.md §5).

        ``factor`` = n_p for n_p identical strings; any positive value scales the same way (the
        capacity multiplier α_b of the uncertainty analysis, docs/model.md §7). The CV gains are
        multiplied by α as well, so that each string of the pack sees the charger of one string:
        the pack at current α i then behaves exactly like the original at i, in the CV phase too.
        """
        if not factor > 0.0:
            raise ValueError(f"capacity factor must be > 0, got {factor}")
        return dataclasses.replace(
            self,
            capacity_ah=self.capacity_ah * factor,
            k_v_per_ah=self.k_v_per_ah / factor,
            b_per_ah=self.b_per_ah / factor,
            r_ohm=self.r_ohm / factor,
            kp_a_per_v=self.kp_a_per_v * factor,
            ki_a_per_vs=self.ki_a_per_vs * factor,
        )

    def for_capacity(self, capacity_ah: float) -> BatteryParams:
        """This pack scaled to ``capacity_ah`` (α = capacity_ah / Q; see :meth:`scaled`)."""
        return self.scaled(capacity_ah / self.capacity_ah)

    def step_args(self) -> tuple[float, ...]:
        """The fields in declaration order: the trailing arguments of :func:`battery_step`."""
        return dataclasses.astuple(self)


def load_battery(name: str = "li_ion_3s") -> BatteryParams:
    """The battery record ``simcore/data/battery/<name>.toml`` as :class:`BatteryParams`."""
    record = load_record("battery", name)
    fields = [f.name for f in dataclasses.fields(BatteryParams)]
    missing = sorted(set(fields) - set(record))
    if missing:
        raise KeyError(f"battery record {name!r} lacks {', '.join(missing)}")
    return BatteryParams(**{key: float(record[key]) for key in fields})


@register_jitable
def commanded_current_a(p_net_w: float, v_term_v: float, eta_charge: float) -> float:
    """Current asked of the battery by the power balance [A], > 0 discharges.

    docs/model.md §5: i_cmd = −P η_ch / V when charging (P > 0), −P / (V η_ch) when discharging.

    Parameters
    ----------
    p_net_w : float
        Net power at the battery [W], > 0 charges.
    v_term_v : float
        Terminal voltage [V].
    eta_charge : float
        Conversion efficiency η_ch [-].
    """
    if p_net_w > 0.0:
        return -p_net_w * eta_charge / v_term_v
    return -p_net_w / (v_term_v * eta_charge)


@register_jitable
def cccv_current_a(
    i_cmd_a: float, v_term_v: float, v_max_v: float, kp: float, ki: float, integral_vs: float
) -> tuple[float, bool]:
    """The CC–CV charge limiter: battery current and whether the CV integrator may integrate.

    docs/model.md §5. While charging (i_cmd < 0) a PI controller on e = V_max − V gives
    i_PI = −(K_p e + K_i ∫e dt) and i = min(max(i_PI, i_cmd), 0): never a larger charge than
    commanded (the surplus is curtailed), never a discharge caused by the charger. When
    discharging, i = i_cmd and the integrator holds.

    Anti-windup by conditional integration: while the clamp holds the integrator stops, unless
    the error would move the controller back out of the clamp (V above V_max at the commanded
    current, V below V_max at zero current), so that a stale integrator unwinds instead of
    letting the voltage overshoot V_max; :func:`cccv_integral_limit` bounds it as well.

    Parameters
    ----------
    i_cmd_a : float
        Commanded current [A], > 0 discharges.
    v_term_v : float
        Terminal voltage the charger sees [V].
    v_max_v : float
        Charge voltage limit [V].
    kp, ki : float
        PI gains [A V-1], [A V-1 s-1].
    integral_vs : float
        Integrator state ∫e dt [V s].

    Returns
    -------
    current_a : float
        Battery current [A].
    integrate : bool
        Whether :func:`cccv_integral_update` may integrate the error this step.
    """
    if i_cmd_a >= 0.0:
        return i_cmd_a, False
    error_v = v_max_v - v_term_v
    i_pi_a = -(kp * error_v + ki * integral_vs)
    if i_pi_a < i_cmd_a:
        return i_cmd_a, error_v < 0.0
    if i_pi_a > 0.0:
        return 0.0, error_v > 0.0
    return i_pi_a, True


@register_jitable
def cccv_integral_update(integral_vs: float, v_term_v: float, v_max_v: float, dt_s: float, integrate: bool) -> float:
    """The CV integrator after one step: ∫e dt + (V_max − V) Δt when ``integrate``, else held [V s].

    docs/model.md §5; ``integrate`` comes from :func:`cccv_current_a` (anti-windup).
    """
    if integrate:
        return integral_vs + (v_max_v - v_term_v) * dt_s
    return integral_vs


@register_jitable
def cccv_integral_limit(integral_vs: float, i_cmd_a: float, ki: float) -> float:
    """The CV integrator kept within the charger's output range: 0 ≤ K_i ∫e dt ≤ −i_cmd [V s].

    While charging, the integral term alone never asks for more charge than is commanded, nor
    for a discharge; when discharging (or with K_i = 0) the integrator is left as it is.
    """
    if i_cmd_a >= 0.0 or ki <= 0.0:
        return integral_vs
    return min(max(integral_vs, 0.0), -i_cmd_a / ki)


@register_jitable
def filter_gain(dt_s: float, t_filter_s: float) -> float:
    """The gain 1 − e^(−Δt/T) of :func:`filtered_current_a` over a step of ``dt_s`` (1 for T = 0, no filter)."""
    if t_filter_s <= 0.0:
        return 1.0
    return 1.0 - math.exp(-dt_s / t_filter_s)


@register_jitable
def filtered_current_a(i_star_a: float, i_a: float, dt_s: float, t_filter_s: float) -> float:
    """Filtered current i* after one step of H(s) = 1/(T s + 1) with i held over the step [A].

    docs/model.md §5. Exact zero-order-hold discretisation: i*_{k+1} = i*_k + (1 − e^(−Δt/T)) (i_k − i*_k),
    so the result does not depend on the step size for a piecewise-constant current. T = 0 is no
    filter (i* = i).
    """
    return filtered_current_with_gain(i_star_a, i_a, filter_gain(dt_s, t_filter_s), t_filter_s)


@register_jitable
def filtered_current_with_gain(i_star_a: float, i_a: float, gain: float, t_filter_s: float) -> float:
    """:func:`filtered_current_a` with its gain (:func:`filter_gain`) computed once for a step size."""
    if t_filter_s <= 0.0:
        return i_a
    return i_star_a + gain * (i_a - i_star_a)


@register_jitable
def terminal_voltage_v(
    it_ah: float,
    i_star_a: float,
    i_a: float,
    e0_v: float,
    k_v_per_ah: float,
    capacity_ah: float,
    a_v: float,
    b_per_ah: float,
    r_ohm: float,
) -> float:
    """Terminal voltage of Tremblay's model [V].

    docs/model.md §5:

    - discharge (i* ≥ 0): V = E₀ − K Q/(Q − it) i* − K Q/(Q − it) it + A e^(−B it) − R_b i
    - charge (i* < 0):    V = E₀ − K Q/(it + 0.1 Q) i* − K Q/(Q − it) it + A e^(−B it) − R_b i

    Valid for 0 ≤ it < Q (the mission ends at SOC_min well before it = Q).

    Parameters
    ----------
    it_ah : float
        Extracted charge [Ah].
    i_star_a : float
        Filtered current i* [A], > 0 discharges.
    i_a : float
        Battery current i [A], > 0 discharges.
    e0_v, k_v_per_ah, capacity_ah, a_v, b_per_ah, r_ohm : float
        E₀ [V], K [V Ah-1], Q [Ah], A [V], B [Ah-1], R_b [Ω].
    """
    polarisation_v_per_a = k_v_per_ah * capacity_ah / (capacity_ah - it_ah)
    if i_star_a < 0.0:
        i_star_term_v = k_v_per_ah * capacity_ah / (it_ah + CHARGE_POLARISATION_OFFSET * capacity_ah) * i_star_a
    else:
        i_star_term_v = polarisation_v_per_a * i_star_a
    return e0_v - i_star_term_v - polarisation_v_per_a * it_ah + a_v * math.exp(-b_per_ah * it_ah) - r_ohm * i_a


@register_jitable
def extracted_charge_ah(it_ah: float, i_a: float, dt_s: float) -> float:
    """Extracted charge after one step, it + i Δt / 3600 [Ah] (docs/model.md §5)."""
    return it_ah + i_a * dt_s / SECONDS_PER_HOUR


@register_jitable
def initial_extracted_charge_ah(soc0: float, capacity_ah: float, ageing: float) -> float:
    """Extracted charge at the initial state of charge, it₀ = (1 − SOC₀) Q λ_batt [Ah] (docs/model.md §5)."""
    return (1.0 - soc0) * capacity_ah * ageing


@register_jitable
def state_of_charge(it_ah: float, capacity_ah: float, ageing: float) -> float:
    """State of charge SOC = 1 − it / (Q λ_batt) [-] (docs/model.md §5)."""
    return 1.0 - it_ah / (capacity_ah * ageing)


@register_jitable
def battery_step(
    it_ah: float,
    i_star_a: float,
    integral_vs: float,
    v_prev_v: float,
    p_net_w: float,
    dt_s: float,
    capacity_ah: float,
    e0_v: float,
    k_v_per_ah: float,
    a_v: float,
    b_per_ah: float,
    r_ohm: float,
    v_max_v: float,
    eta_charge: float,
    t_filter_s: float,
    ageing: float,
    kp_a_per_v: float,
    ki_a_per_vs: float,
) -> tuple[float, float, float, float, float]:
    """One energy step of the battery under the net power ``p_net_w`` (docs/model.md §5, §6).

    In this order: the commanded current from the power and the previous terminal voltage
    (:func:`commanded_current_a`); the CC–CV limiter on the same voltage (:func:`cccv_current_a`,
    :func:`cccv_integral_update`, :func:`cccv_integral_limit`); the current, held over the step,
    advances the filter and the extracted charge; the new state gives the terminal voltage
    (:func:`terminal_voltage_v`). The V–i loop is thus broken with a one-step lag (module
    docstring). A full pack accepts no more charge than brings ``it`` to 0.

    Parameters
    ----------
    it_ah, i_star_a, integral_vs : float
        State: extracted charge [Ah], filtered current [A], CV integrator [V s].
    v_prev_v : float
        Terminal voltage at the end of the previous step [V].
    p_net_w : float
        Net power at the battery over the step [W], > 0 charges.
    dt_s : float
        Energy step [s].
    capacity_ah, …, ki_a_per_vs : float
        The fields of :class:`BatteryParams` in declaration order
        (``*params.step_args()``); ``ageing`` enters only the state of charge and is unused here.

    Returns
    -------
    it_ah, i_star_a, integral_vs : float
        The state at the end of the step.
    v_term_v : float
        Terminal voltage at the end of the step [V].
    i_a : float
        Battery current held over the step [A], > 0 discharges.
    """
    return battery_step_with_gain(
        it_ah, i_star_a, integral_vs, v_prev_v, p_net_w, dt_s, capacity_ah, e0_v, k_v_per_ah, a_v, b_per_ah,
        r_ohm, v_max_v, eta_charge, t_filter_s, ageing, kp_a_per_v, ki_a_per_vs, filter_gain(dt_s, t_filter_s),
    )  # fmt: skip


@register_jitable
def battery_step_with_gain(
    it_ah: float,
    i_star_a: float,
    integral_vs: float,
    v_prev_v: float,
    p_net_w: float,
    dt_s: float,
    capacity_ah: float,
    e0_v: float,
    k_v_per_ah: float,
    a_v: float,
    b_per_ah: float,
    r_ohm: float,
    v_max_v: float,
    eta_charge: float,
    t_filter_s: float,
    ageing: float,
    kp_a_per_v: float,
    ki_a_per_vs: float,
    gain: float,
) -> tuple[float, float, float, float, float]:
    """:func:`battery_step` with the filter's gain over ``dt_s`` given (:func:`filter_gain`): an engine
    that takes many steps of one size computes it once."""
    i_cmd_a = commanded_current_a(p_net_w, v_prev_v, eta_charge)
    i_a, integrate = cccv_current_a(i_cmd_a, v_prev_v, v_max_v, kp_a_per_v, ki_a_per_vs, integral_vs)
    i_full_a = -it_ah * SECONDS_PER_HOUR / dt_s
    if i_a < i_full_a:
        i_a = i_full_a
        integrate = False
    integral_vs = cccv_integral_update(integral_vs, v_prev_v, v_max_v, dt_s, integrate)
    integral_vs = cccv_integral_limit(integral_vs, i_cmd_a, ki_a_per_vs)
    i_star_a = filtered_current_with_gain(i_star_a, i_a, gain, t_filter_s)
    it_ah = max(extracted_charge_ah(it_ah, i_a, dt_s), 0.0)  # the full-pack limit, free of rounding
    v_term_v = terminal_voltage_v(it_ah, i_star_a, i_a, e0_v, k_v_per_ah, capacity_ah, a_v, b_per_ah, r_ohm)
    return it_ah, i_star_a, integral_vs, v_term_v, i_a


@register_jitable
def cv_loop_current_a(
    it_ah: float,
    i_star_a: float,
    integral_vs: float,
    e0_v: float,
    k_v_per_ah: float,
    capacity_ah: float,
    a_v: float,
    b_per_ah: float,
    r_ohm: float,
    v_max_v: float,
    kp_a_per_v: float,
    ki_a_per_vs: float,
) -> tuple[float, float]:
    """The current of the CV charger's PI with its loop closed, and the voltage it gives [A], [V].

    docs/model.md §6, "CV steps". With the PI in control, i = −(K_p (V_max − V) + K_i ∫e dt) and
    V = E − R_b i, E the terminal voltage at zero current (:func:`terminal_voltage_v`). Without the
    one-step lag of :func:`battery_step` the loop is algebraic:
    i = −(K_p (V_max − E) + K_i ∫e dt) / (1 + K_p R_b). The lagged loop of the energy steps has the
    same fixed point; its one-step mode z = −K_p R_b decays within a few steps.
    """
    e_v = terminal_voltage_v(it_ah, i_star_a, 0.0, e0_v, k_v_per_ah, capacity_ah, a_v, b_per_ah, r_ohm)
    i_a = -(kp_a_per_v * (v_max_v - e_v) + ki_a_per_vs * integral_vs) / (1.0 + kp_a_per_v * r_ohm)
    return i_a, e_v - r_ohm * i_a


@register_jitable
def _cv_rates(
    it_ah, i_star_a, integral_vs, e0_v, k_v_per_ah, capacity_ah, a_v, b_per_ah, r_ohm, v_max_v, t_filter_s,
    kp_a_per_v, ki_a_per_vs,
):  # fmt: skip
    """d(it)/dt [Ah s-1], di*/dt [A s-1] and d(∫e dt)/dt [V] of the closed CV loop (:func:`cv_loop_current_a`)."""
    i_a, v_v = cv_loop_current_a(
        it_ah, i_star_a, integral_vs, e0_v, k_v_per_ah, capacity_ah, a_v, b_per_ah, r_ohm, v_max_v, kp_a_per_v,
        ki_a_per_vs,
    )  # fmt: skip
    return i_a / SECONDS_PER_HOUR, (i_a - i_star_a) / t_filter_s, v_max_v - v_v


@register_jitable
def cv_substeps(
    dt_s: float, k_v_per_ah: float, r_ohm: float, t_filter_s: float, kp_a_per_v: float, ki_a_per_vs: float
) -> int:
    """The Runge–Kutta substeps of a CV step of ``dt_s`` (:func:`cv_step`): each at most the inverse of
    a bound of the closed loop's fastest rate (docs/model.md §6, "CV steps"), 2 at least; 0 without a
    current filter (T = 0: i* = i, the loop has no state of its own to integrate).

    The rate bound is the sum of the filter's, (1 + K_p c / (1 + K_p R_b)) / T with c = K Q / (0.1 Q)
    the largest charge-branch polarisation, and the integrator's, K_i R_b / (1 + K_p R_b).
    """
    if t_filter_s <= 0.0:
        return 0
    loop = 1.0 + kp_a_per_v * r_ohm
    c_ohm = k_v_per_ah / CHARGE_POLARISATION_OFFSET
    rate = (1.0 + kp_a_per_v * c_ohm / loop) / t_filter_s + ki_a_per_vs * r_ohm / loop
    return max(2, int(math.ceil(dt_s * rate)))


@register_jitable
def cv_step(
    it_ah: float,
    i_star_a: float,
    integral_vs: float,
    dt_s: float,
    n_sub: int,
    capacity_ah: float,
    e0_v: float,
    k_v_per_ah: float,
    a_v: float,
    b_per_ah: float,
    r_ohm: float,
    v_max_v: float,
    t_filter_s: float,
    kp_a_per_v: float,
    ki_a_per_vs: float,
) -> tuple[float, float, float, float, float]:
    """One step of ``dt_s`` of a pack whose charger's PI is in control throughout (docs/model.md §6,
    "CV steps"): the closed loop (:func:`cv_loop_current_a`) integrated by the classical fourth-order
    Runge–Kutta method in ``n_sub`` substeps (:func:`cv_substeps`).

    The state is it, i* and ∫e dt; d(it)/dt = i / 3600, di*/dt = (i − i*) / T, d(∫e dt)/dt = V_max − V.
    It does not depend on the net power, as long as every instant of the step charges by more than
    the PI asks for (the caller's test). Returns the state at the end of the step, its terminal
    voltage and current, as :func:`battery_step` does.
    """
    h = dt_s / n_sub
    pack = (e0_v, k_v_per_ah, capacity_ah, a_v, b_per_ah, r_ohm, v_max_v, t_filter_s, kp_a_per_v, ki_a_per_vs)
    y0, y1, y2 = it_ah, i_star_a, integral_vs
    for _ in range(n_sub):
        a0, a1, a2 = _cv_rates(y0, y1, y2, *pack)
        b0, b1, b2 = _cv_rates(y0 + 0.5 * h * a0, y1 + 0.5 * h * a1, y2 + 0.5 * h * a2, *pack)
        c0, c1, c2 = _cv_rates(y0 + 0.5 * h * b0, y1 + 0.5 * h * b1, y2 + 0.5 * h * b2, *pack)
        d0, d1, d2 = _cv_rates(y0 + h * c0, y1 + h * c1, y2 + h * c2, *pack)
        y0 += h / 6.0 * (a0 + 2.0 * b0 + 2.0 * c0 + d0)
        y1 += h / 6.0 * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
        y2 += h / 6.0 * (a2 + 2.0 * b2 + 2.0 * c2 + d2)
    i_a, v_v = cv_loop_current_a(y0, y1, y2, *pack[:7], kp_a_per_v, ki_a_per_vs)
    return y0, y1, y2, v_v, i_a


def initial_state(params: BatteryParams, soc0: float) -> tuple[float, float, float, float]:
    """State at take-off for :func:`battery_step`: (it₀, i* = 0, ∫e = 0, V₀) with V₀ at rest.

    docs/model.md §5: it₀ = (1 − SOC₀) Q λ_batt; the pack has rested, so i* = i = 0.
    """
    it0_ah = initial_extracted_charge_ah(soc0, params.capacity_ah, params.ageing)
    v0_v = terminal_voltage_v(
        it0_ah, 0.0, 0.0, params.e0_v, params.k_v_per_ah, params.capacity_ah, params.a_v, params.b_per_ah, params.r_ohm
    )
    return it0_ah, 0.0, 0.0, v0_v
