"""Mission patterns: the study's diamond, the lawn-mower grid, the variable-altitude diamond and user waypoints.

docs/model.md §3. Each pattern builds a :class:`~simcore.trajectory.Trajectory` (an optional entry
path flown once, then a closed loop of waypoints) in north–east metres from the start point,
every waypoint with its altitude above ground, and names for each leg the request field that sets
its length, so that :func:`~simcore.trajectory.check_flyable` can name it in an error.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from simcore.trajectory import Trajectory, TrajectoryError


def _check_points(points: np.ndarray, field: str, closed: bool) -> None:
    if not np.all(np.isfinite(points)):
        raise TrajectoryError(field, "waypoints must be finite numbers")
    following = np.roll(points, -1, axis=0) if closed else points[1:]
    current = points if closed else points[:-1]
    repeated = np.flatnonzero(np.hypot(*(following - current).T) < 1e-6)
    if repeated.size:
        i = int(repeated[0])
        raise TrajectoryError(field, f"waypoint {i} is repeated by the next one ({points[i, 0]:g}, {points[i, 1]:g})")


def from_waypoints(loop_ne: ArrayLike, entry_ne: ArrayLike | None = None, altitude_agl_m: float = 100.0) -> Trajectory:
    """A user trajectory: a closed loop (north, east) [m], after an optional entry path. docs/model.md §3.

    Without an entry path the aircraft starts at the first loop waypoint.
    """
    loop = np.asarray(loop_ne, dtype=float)
    if loop.ndim != 2 or loop.shape[1] != 2 or loop.shape[0] < 3:
        raise TrajectoryError("mission.waypoints_ne_m", "the loop needs at least 3 (north, east) points")
    _check_points(loop, "mission.waypoints_ne_m", closed=True)
    entry = np.zeros((0, 2)) if entry_ne is None else np.asarray(entry_ne, dtype=float).reshape(-1, 2)
    if entry.shape[0]:
        _check_points(np.vstack([entry, loop[:1]]), "mission.entry_waypoints_ne_m", closed=False)
    k, n = entry.shape[0], loop.shape[0]
    return Trajectory(
        name="waypoints",
        entry_ne_m=entry,
        entry_agl_m=np.full(k, altitude_agl_m),
        loop_ne_m=loop,
        loop_agl_m=np.full(n, altitude_agl_m),
        leg_fields=("mission.entry_waypoints_ne_m",) * k + ("mission.waypoints_ne_m",) * n,
    )


def _diamond_vertices(first_ne: np.ndarray, leg_m: float, first_heading_deg: float) -> np.ndarray:
    """Four vertices of a square flown clockwise from ``first_ne``, first leg on ``first_heading_deg``."""
    headings = np.radians(first_heading_deg + np.array([0.0, 90.0, 180.0]))
    steps = leg_m * np.column_stack([np.cos(headings), np.sin(headings)])
    return np.vstack([first_ne, first_ne + np.cumsum(steps, axis=0)])


def diamond(entry_leg_m: float = 250.0, leg_m: float = 250.0, altitude_agl_m: float = 100.0) -> Trajectory:
    """The study's pattern (docs/model.md §3): a straight leg north, a 135° right turn, then a diamond.

    The diamond is a square rotated 45° to the entry leg, flown clockwise with 90° right turns:
    leg courses 135°, 225°, 315°, 45°. Its first vertex is the end of the entry leg.
    """
    loop = _diamond_vertices(np.array([entry_leg_m, 0.0]), leg_m, 135.0)
    return Trajectory(
        name="diamond",
        entry_ne_m=np.zeros((1, 2)),
        entry_agl_m=np.array([altitude_agl_m]),
        loop_ne_m=loop,
        loop_agl_m=np.full(4, altitude_agl_m),
        leg_fields=("mission.diamond.entry_leg_m",) + ("mission.diamond.leg_m",) * 4,
    )


def lawnmower(
    leg_m: float = 400.0, spacing_m: float = 100.0, legs: int = 4, altitude_agl_m: float = 100.0
) -> Trajectory:
    """A lawn-mower search grid (docs/model.md §3): ``legs`` parallel north–south legs ``spacing_m`` apart.

    The first leg runs north from the start point; the grid steps east; the last point returns to
    the start to close the loop (along the southern edge for an even number of legs).
    """
    if legs < 2:
        raise TrajectoryError("mission.lawnmower.legs", "a lawn-mower grid needs at least 2 legs")
    points = []
    fields = []
    for i in range(legs):
        east = i * spacing_m
        ends = [(0.0, east), (leg_m, east)] if i % 2 == 0 else [(leg_m, east), (0.0, east)]
        points.extend(ends)
        fields.extend(["mission.lawnmower.leg_m", "mission.lawnmower.spacing_m"])
    return Trajectory(
        name="lawnmower",
        entry_ne_m=np.zeros((0, 2)),
        entry_agl_m=np.zeros(0),
        loop_ne_m=np.array(points),
        loop_agl_m=np.full(len(points), altitude_agl_m),
        leg_fields=tuple(fields),
    )


def variable_altitude_diamond(
    entry_leg_m: float = 250.0,
    leg_m: float = 250.0,
    transition_m: float = 400.0,
    climb_m: float = 25.0,
    buffer_m: float = 50.0,
    altitude_agl_m: float = 100.0,
) -> Trajectory:
    """Two diamonds joined by a straight climbing transition (docs/model.md §3).

    After the entry leg and the 135° turn, one loop is: the diamond at the base altitude; from its
    north vertex a straight transition of ``transition_m`` northward, level for ``buffer_m`` after
    the turn, climbing ``climb_m`` over the middle, level for ``buffer_m`` before the next turn; a
    diamond at the new ceiling whose south vertex ends the transition; and the transition flown
    back, descending. Every turn is a 45° left or a 90° right turn.
    """
    if transition_m <= 2.0 * buffer_m:
        raise TrajectoryError(
            "mission.variable_altitude.buffer_m",
            f"the two buffers ({buffer_m:g} m each) leave nothing of the {transition_m:g} m transition for the climb",
        )
    base, ceiling = altitude_agl_m, altitude_agl_m + climb_m
    if ceiling <= 0.0:
        raise TrajectoryError("mission.variable_altitude.climb_m", f"the upper diamond would be at {ceiling:g} m AGL")
    north = np.array([1.0, 0.0])
    lower = _diamond_vertices(np.array([entry_leg_m, 0.0]), leg_m, 135.0)
    top = lower[0] + transition_m * north
    upper = _diamond_vertices(top, leg_m, 315.0)
    climb_start, climb_end = lower[0] + buffer_m * north, top - buffer_m * north
    diamond_field, buffer_field, transition_field = (
        "mission.diamond.leg_m",
        "mission.variable_altitude.buffer_m",
        "mission.variable_altitude.transition_m",
    )
    points: list[np.ndarray] = [*lower, lower[0]]
    altitudes = [base] * 5
    fields = [diamond_field] * 4
    # Up: buffer, climb, buffer (buffers vanish when zero), then the upper diamond.
    up = [(climb_start, base, buffer_field), (climb_end, ceiling, transition_field)] if buffer_m > 0 else []
    for point, altitude, field in up:
        points.append(point)
        altitudes.append(altitude)
        fields.append(field)
    fields.append(buffer_field if buffer_m > 0 else transition_field)
    points.extend([*upper, top])
    altitudes.extend([ceiling] * 5)
    fields.extend([diamond_field] * 4)
    down = [(climb_end, ceiling, buffer_field), (climb_start, base, transition_field)] if buffer_m > 0 else []
    for point, altitude, field in down:
        points.append(point)
        altitudes.append(altitude)
        fields.append(field)
    fields.append(buffer_field if buffer_m > 0 else transition_field)
    return Trajectory(
        name="variable_altitude_diamond",
        entry_ne_m=np.zeros((1, 2)),
        entry_agl_m=np.array([base]),
        loop_ne_m=np.array(points),
        loop_agl_m=np.array(altitudes),
        leg_fields=("mission.diamond.entry_leg_m", *fields),
    )


def loiter(radius_m: float = 60.0, sides: int = 12, altitude_agl_m: float = 100.0) -> Trajectory:
    """A loiter circle of ``radius_m`` flown clockwise as a regular polygon of ``sides`` waypoints. docs/model.md §3.

    The centre lies ``radius_m`` east of the origin. The aircraft starts ``radius_m`` south of the
    first corner on a straight entry leg north into the circle, which it then flies clockwise
    (right turns). The polygon circumscribes the circle (its legs touch it at their middles, the
    first at the origin) and the turns at its corners cut inside, so the flown path stays close to
    the circle on both sides.
    """
    if sides < 3:
        raise TrajectoryError("mission.loiter.radius_m", "a loiter polygon needs at least 3 sides")
    vertex_r = radius_m / np.cos(np.pi / sides)
    # bearings from the centre (from north, clockwise); the origin is due west (270°) of the centre
    bearings = np.radians(270.0 - 180.0 / sides + 360.0 * np.arange(sides) / sides)
    loop = np.array([0.0, radius_m]) + vertex_r * np.column_stack([np.cos(bearings), np.sin(bearings)])
    return Trajectory(
        name="loiter",
        entry_ne_m=loop[:1] - np.array([[radius_m, 0.0]]),
        entry_agl_m=np.array([altitude_agl_m]),
        loop_ne_m=loop,
        loop_agl_m=np.full(sides, altitude_agl_m),
        leg_fields=("mission.loiter.radius_m",) * (sides + 1),
    )
