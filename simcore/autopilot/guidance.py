"""Pure-pursuit waypoint guidance (docs/model.md §2).

The aircraft at P follows the segment from S to E. The look-ahead point R = S + ξ_R r_SE lies on
the segment's line at distance L₁ from P:

    | r_PS + ξ_R r_SE |² = L₁²   ⇔   |r_SE|² ξ² + 2 (r_PS · r_SE) ξ + |r_PS|² − L₁² = 0

and the larger root is taken (forward progress); past the end (ξ_R > 1) the aircraft aims at E.
The look-ahead distance adapts to the cross-track error d, L₁ = max(L₁,min, d + L₁,0), which
exceeds d whenever L₁,0 > 0, so the root is always real. The heading command is
ψ_cmd = atan2(r_PR · e_y, r_PR · e_x) with e_x north, e_y east. The aircraft switches to the next
segment when it is within the acceptance radius R_t of E, or when the progress
λ = (r_SP · r_SE)/|r_SE|² exceeds 1 (the dimensionless form of the study's criterion).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def pursuit_point(
    start_n: float,
    start_e: float,
    end_n: float,
    end_e: float,
    pos_n: float,
    pos_e: float,
    l1_min_m: float,
    l1_offset_m: float,
) -> tuple[float, float, float, float]:
    """Look-ahead point on segment S→E for an aircraft at P.

    Returns
    -------
    (north, east, progress, cross_track)
        The look-ahead point R [m], the progress λ [-] and the signed cross-track error
        (positive right of the segment) [m].
    """
    se_n, se_e = end_n - start_n, end_e - start_e
    ps_n, ps_e = start_n - pos_n, start_e - pos_e
    a = se_n * se_n + se_e * se_e
    b = ps_n * se_n + ps_e * se_e
    progress = -b / a
    # Cross product r_SE × r_SP: positive when P lies to the right of the course S→E.
    cross_track = (se_n * -ps_e - se_e * -ps_n) / math.sqrt(a)
    l1 = max(l1_min_m, abs(cross_track) + l1_offset_m)
    c = ps_n * ps_n + ps_e * ps_e - l1 * l1
    disc = b * b - a * c
    xi = (-b + math.sqrt(disc)) / a if disc > 0.0 else progress
    if xi > 1.0:
        return end_n, end_e, progress, cross_track
    return start_n + xi * se_n, start_e + xi * se_e, progress, cross_track


@njit(cache=True)
def pursue(
    points_ne: np.ndarray,
    next_index: np.ndarray,
    segment: int,
    pos_n: float,
    pos_e: float,
    l1_min_m: float,
    l1_offset_m: float,
    acceptance_m: float,
) -> tuple[float, int, float, float]:
    """Heading command along a route, switching segments when one is done.

    Parameters
    ----------
    points_ne : (N, 2) array
        Waypoints [m]; the segment ``k`` runs from ``points_ne[k]`` to ``points_ne[next_index[k]]``.
    next_index : (N,) int array
        Successor of each waypoint (a closed loop points back to its first waypoint).
    segment : int
        Current segment.
    pos_n, pos_e : float
        Aircraft position [m].

    Returns
    -------
    (psi_cmd, segment, progress, cross_track)
        Heading command in [−π, π) [rad], the (possibly advanced) segment, its progress λ and the
        signed cross-track error [m].
    """
    end = next_index[segment]
    to_end_n, to_end_e = points_ne[end, 0] - pos_n, points_ne[end, 1] - pos_e
    se_n = points_ne[end, 0] - points_ne[segment, 0]
    se_e = points_ne[end, 1] - points_ne[segment, 1]
    progress = ((pos_n - points_ne[segment, 0]) * se_n + (pos_e - points_ne[segment, 1]) * se_e) / (
        se_n * se_n + se_e * se_e
    )
    if math.sqrt(to_end_n * to_end_n + to_end_e * to_end_e) <= acceptance_m or progress > 1.0:
        segment = end
        end = next_index[segment]
    r_n, r_e, progress, cross_track = pursuit_point(
        points_ne[segment, 0],
        points_ne[segment, 1],
        points_ne[end, 0],
        points_ne[end, 1],
        pos_n,
        pos_e,
        l1_min_m,
        l1_offset_m,
    )
    psi_cmd = math.atan2(r_e - pos_e, r_n - pos_n)
    return psi_cmd, segment, progress, cross_track
