"""Forecast-driven clouds: an hourly cloud-cover forecast turned into a time-varying cloud process.

docs/model.md §4.2.1. In each forecast hour the chance of being cloudy equals that hour's cover c
and the mean episode length t₀ + t₁ is the forecast's ``episode_h`` E, so t₀ = c E and
t₁ = (1 − c) E; where one of them would fall below the dwell floor t_min + Δt the cover is kept
and the cycle stretches (:func:`episode_durations_h`). The layer mix of an hour sets the opacity
of the cloudy episodes entered in it (:func:`layer_opacity`). :func:`cloud_schedule` lays the
hours onto the cloud grid as a :class:`~simcore.clouds.CloudSchedule`.

Pure functions and one parameter object; :func:`simcore.mission.cloud_forecast` builds the
:class:`CloudForecast` from a request.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from simcore.clouds import PARTIAL_OPACITY_MIN, PARTIAL_OPACITY_RANGE, CloudParams, CloudSchedule

#: Per-layer opacity of a cloudy episode (docs/model.md §4.2.1): (p_op, partial minimum, partial
#: range) for low, mid and high cloud. *Ours*, set from the cloud-type transmittances of Kasten &
#: Czeplak (1980) and the cloud-type signatures of Duchon & O'Malley (1999): low cloud (stratus,
#: stratocumulus, cumulus) transmits the least and is the one that blocks the sun outright; high
#: cloud (cirrus) thins the beam and never blocks it.
LAYER_OPACITY: dict[str, tuple[float, float, float]] = {
    "low": (0.7, 0.5, 0.4),
    "mid": (0.4, 0.3, 0.5),
    "high": (0.0, 0.05, 0.3),
}
LAYERS = ("low", "mid", "high")


@dataclass(frozen=True)
class CloudForecast:
    """An hourly cloud forecast on the mission clock (docs/model.md §4.2.1).

    Attributes
    ----------
    hour_start_h : numpy.ndarray, shape (hours,)
        Start of each forecast hour, hours after take-off in local standard time [h] (increasing
        by 1 h; the first ≤ 0).
    cover : numpy.ndarray, shape (hours,)
        Total cloud cover c [-], 0 … 1.
    layer_cover : numpy.ndarray or None, shape (hours, 3)
        Low, mid and high cloud cover [-] (NaN where not given), or None.
    temperature_c : numpy.ndarray or None, shape (hours,)
        Air temperature at 2 m at the start of each hour [°C] (NaN where not given), or None.
    episode_h : float
        E = t₀ + t₁, the mean length of a cloudy plus a clear episode [h].
    """

    hour_start_h: np.ndarray
    cover: np.ndarray
    layer_cover: np.ndarray | None
    temperature_c: np.ndarray | None
    episode_h: float

    def hour_index(self, t_h: ArrayLike) -> np.ndarray:
        """Index of the forecast hour holding each time [h after take-off]; the last hour persists after it."""
        index = np.searchsorted(self.hour_start_h, np.asarray(t_h, dtype=float) + 1e-9, side="right") - 1
        return np.clip(index, 0, self.hour_start_h.size - 1)

    def covers(self, t_h: float) -> bool:
        """Whether the forecast hours span take-off to ``t_h`` hours after it."""
        return bool(self.hour_start_h[0] <= 1e-9 and self.hour_start_h[-1] + 1.0 >= t_h - 1e-9)

    def ground_temperature_c(self, t_h: ArrayLike) -> np.ndarray | None:
        """Forecast air temperature at ``t_h`` hours after take-off, linear between hours [°C]; None if not given."""
        if self.temperature_c is None:
            return None
        given = ~np.isnan(self.temperature_c)
        if not given.any():
            return None
        return np.interp(np.asarray(t_h, dtype=float), self.hour_start_h[given], self.temperature_c[given])


def episode_durations_h(cover: ArrayLike, episode_h: float, floor_h: float) -> tuple[np.ndarray, np.ndarray]:
    """Mean cloudy and clear durations (t₀, t₁) of an hour of cover c [h]. docs/model.md §4.2.1.

    t₀ = c E and t₁ = (1 − c) E. Where one of them falls below the dwell floor d = t_min + Δt it is
    set to d and the other becomes d (1 − c)/c (or d c/(1 − c)), which keeps the cloudy fraction
    t₀/(t₀ + t₁) = c and stretches the cycle; c = 0 gives t₁ = ∞ (never cloudy), c = 1 gives t₀ = ∞.
    """
    c = np.clip(np.asarray(cover, dtype=float), 0.0, 1.0)
    t0, t1 = c * episode_h, (1.0 - c) * episode_h
    with np.errstate(divide="ignore", invalid="ignore"):
        short_cloudy = t0 < floor_h
        t1 = np.where(short_cloudy, np.where(c > 0.0, floor_h * (1.0 - c) / np.where(c > 0.0, c, 1.0), np.inf), t1)
        t0 = np.where(short_cloudy, floor_h, t0)
        short_clear = t1 < floor_h
        t0 = np.where(short_clear, np.where(c < 1.0, floor_h * c / np.where(c < 1.0, 1.0 - c, 1.0), np.inf), t0)
        t1 = np.where(short_clear, floor_h, t1)
    return t0, t1


def leave_probabilities(mean_h: ArrayLike, min_dwell_min: float, step_min: float) -> np.ndarray:
    """Per-step probability of leaving a state of mean duration t_i once t_min has passed, Δt/(t_i − t_min).

    docs/model.md §4.2; an infinite t_i gives 0, and the result is capped at 1.
    """
    excess_min = 60.0 * np.asarray(mean_h, dtype=float) - min_dwell_min
    with np.errstate(divide="ignore"):
        return np.minimum(step_min / excess_min, 1.0)


def layer_opacity(layer_cover: ArrayLike, p_opaque: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Opacity parameters (p_op, partial minimum, partial range) of each hour's cloudy episodes.

    docs/model.md §4.2.1. The layers weigh in by their share w_l = c_l / Σ c_l of the layer covers
    (missing layers count 0): p_op = Σ w_l p_op,l, and the partial range is the mean of the layers'
    ranges weighted by w_l (1 − p_op,l), their share of the partial episodes. An hour without any
    layer cover keeps the request's ``p_opaque`` and the partial range 0.2 + 0.6 ξ₂ of §4.2.

    Parameters
    ----------
    layer_cover : array_like, shape (hours, 3)
        Low, mid, high cover [-]; NaN where not given.
    p_opaque : float
        The request's p_op, for hours without layer cover [-].
    """
    cover = np.nan_to_num(np.asarray(layer_cover, dtype=float), nan=0.0)
    table = np.array([LAYER_OPACITY[name] for name in LAYERS])  # (3, 3): layer × (p_op, min, range)
    total = cover.sum(axis=1)
    has_layers = total > 0.0
    weight = cover / np.where(has_layers, total, 1.0)[:, None]
    p_op = weight @ table[:, 0]
    partial_weight = weight * (1.0 - table[:, 0])
    partial_total = partial_weight.sum(axis=1)
    partial_weight /= np.where(partial_total > 0.0, partial_total, 1.0)[:, None]
    return (
        np.where(has_layers, p_op, p_opaque),
        np.where(has_layers, partial_weight @ table[:, 1], PARTIAL_OPACITY_MIN),
        np.where(has_layers, partial_weight @ table[:, 2], PARTIAL_OPACITY_RANGE),
    )


def cloud_schedule(forecast: CloudForecast, params: CloudParams, n_grid: int) -> CloudSchedule:
    """The forecast laid onto the cloud grid of ``n_grid`` samples. docs/model.md §4.2.1.

    Sample k (time k Δt after take-off) takes the forecast hour that holds it: the step from
    sample k − 1 into it and an episode entered at it use that hour's t₀, t₁ and opacity; the
    initial state is clear with probability 1 − c of the take-off hour.
    """
    floor_h = (params.min_dwell_min + params.step_min) / 60.0
    t0, t1 = episode_durations_h(forecast.cover, forecast.episode_h, floor_h)
    p_from_cloudy = leave_probabilities(t0, params.min_dwell_min, params.step_min)
    p_from_clear = leave_probabilities(t1, params.min_dwell_min, params.step_min)
    hours = forecast.cover.size
    if forecast.layer_cover is None:
        p_op = np.full(hours, params.p_opaque)
        partial_min, partial_range = np.full(hours, PARTIAL_OPACITY_MIN), np.full(hours, PARTIAL_OPACITY_RANGE)
    else:
        p_op, partial_min, partial_range = layer_opacity(forecast.layer_cover, params.p_opaque)
    index = forecast.hour_index(np.arange(n_grid) * params.step_min / 60.0)
    return CloudSchedule(
        p_from_cloudy=np.ascontiguousarray(p_from_cloudy[index]),
        p_from_clear=np.ascontiguousarray(p_from_clear[index]),
        clear_probability_initial=float(1.0 - np.clip(forecast.cover[index[0]], 0.0, 1.0)),
        p_opaque=np.ascontiguousarray(p_op[index]),
        partial_min=np.ascontiguousarray(partial_min[index]),
        partial_range=np.ascontiguousarray(partial_range[index]),
    )


__all__ = [
    "LAYERS",
    "LAYER_OPACITY",
    "CloudForecast",
    "cloud_schedule",
    "episode_durations_h",
    "layer_opacity",
    "leave_probabilities",
]
