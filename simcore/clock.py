"""The operator's clock: IANA time zones, the standard meridian and local standard time.

docs/model.md §4.5. The solar geometry of §4.1 runs on local standard time (LST), the mean time
of a standard meridian l_ST with no daylight saving: LST = UTC + l_ST/15° h. An operator reads a
clock in a time zone, daylight saving included. This module converts between the two:

- the standard meridian of a zone is 15° × its standard UTC offset (the offset less daylight
  saving) on the mission's date; without a zone it is the nautical meridian 15° × round(l/15°) of
  the site's longitude;
- a clock time that does not exist (the hour skipped when clocks spring forward) is an error; one
  that occurs twice (the hour repeated when clocks fall back) is taken at its first occurrence,
  still in daylight saving time.

Functions take plain values (a zone name, a date, hours), never a request.
"""

from __future__ import annotations

import datetime as dt
import math
from dataclasses import dataclass
from functools import cache
from zoneinfo import ZoneInfo, ZoneInfoNotFoundError, available_timezones

#: Rotation of the Earth relative to the mean sun [deg h-1].
DEGREES_PER_HOUR = 15.0


class ClockError(ValueError):
    """A clock time or zone that cannot be used; ``field`` names the request field."""

    def __init__(self, field: str, message: str) -> None:
        super().__init__(f"{field}: {message}")
        self.field = field
        self.message = message


@dataclass(frozen=True)
class StartClock:
    """The start of a mission on both clocks.

    Attributes
    ----------
    lst_date : datetime.date
        Calendar date of the start in local standard time.
    lst_h : float
        Start in local standard time [h], in [0, 24).
    local_date : datetime.date
        Calendar date of the start on the operator's clock.
    local_hhmm : str
        Start on the operator's clock, ``"HH:MM"``.
    utc_offset : str
        Offset of the operator's clock from UTC at the start, ``"+02:00"``.
    standard_meridian_deg : float
        l_ST of the LST, east positive [deg].
    timezone : str or None
        IANA name of the operator's zone; None when the clock is the meridian's standard time.
    """

    lst_date: dt.date
    lst_h: float
    local_date: dt.date
    local_hhmm: str
    utc_offset: str
    standard_meridian_deg: float
    timezone: str | None

    @property
    def lst_hhmm(self) -> str:
        return hours_to_hhmm(self.lst_h)


def hours_to_hhmm(hours: float) -> str:
    """Decimal hours → ``"HH:MM"`` (rounded to the minute, wrapped to one day)."""
    total = int(round(hours * 60.0)) % (24 * 60)
    return f"{total // 60:02d}:{total % 60:02d}"


@cache
def time_zone(name: str) -> ZoneInfo:
    """The IANA zone ``name`` (from the ``tzdata`` package where the system has none).

    Raises
    ------
    ClockError
        For a name that is not an IANA zone (field ``location.timezone``).
    """
    try:
        return ZoneInfo(name)
    except (ZoneInfoNotFoundError, ValueError) as err:
        raise ClockError("location.timezone", f"unknown IANA time zone {name!r} (e.g. 'Europe/Warsaw')") from err


@cache
def zone_names() -> tuple[str, ...]:
    """Every IANA zone name, sorted."""
    return tuple(sorted(available_timezones()))


def standard_offset_h(zone_name: str, date: dt.date) -> float:
    """The zone's standard UTC offset on ``date`` [h]: its offset at noon less daylight saving."""
    noon = dt.datetime.combine(date, dt.time(12), tzinfo=time_zone(zone_name))
    return ((noon.utcoffset() or dt.timedelta()) - (noon.dst() or dt.timedelta())).total_seconds() / 3600.0


def zone_meridian_deg(zone_name: str, date: dt.date) -> float:
    """Standard meridian of a zone, l_ST = 15° × standard UTC offset [deg] (may exceed 180° east of the date line)."""
    return DEGREES_PER_HOUR * standard_offset_h(zone_name, date)


def nautical_meridian_deg(longitude_deg: float) -> float:
    """The meridian of the nautical time zone of a longitude, 15° × round(l/15°) [deg]."""
    return DEGREES_PER_HOUR * math.floor(longitude_deg / DEGREES_PER_HOUR + 0.5)


def site_meridian_deg(
    standard_meridian_deg: float | None, zone_name: str | None, longitude_deg: float, date: dt.date
) -> float:
    """l_ST of a site: the given meridian, else the zone's, else the nautical one (docs/model.md §4.5)."""
    if standard_meridian_deg is not None:
        return standard_meridian_deg
    if zone_name is not None:
        return zone_meridian_deg(zone_name, date)
    return nautical_meridian_deg(longitude_deg)


def format_offset(offset_h: float) -> str:
    """UTC offset in hours → ``"+05:30"``."""
    minutes = int(round(offset_h * 60.0))
    sign = "+" if minutes >= 0 else "-"
    return f"{sign}{abs(minutes) // 60:02d}:{abs(minutes) % 60:02d}"


def local_to_utc(date: dt.date, local_h: float, zone_name: str) -> dt.datetime:
    """The UTC instant of a clock time in a zone (docs/model.md §4.5).

    Raises
    ------
    ClockError
        For a clock time that does not exist on that date (field ``start_time_local``). A time
        that occurs twice is the first occurrence (``fold = 0``, daylight saving time).
    """
    zone = time_zone(zone_name)
    wall = dt.datetime.combine(date, dt.time()) + dt.timedelta(hours=local_h)
    first = wall.replace(tzinfo=zone, fold=0)
    utc = first.astimezone(dt.UTC)
    if utc.astimezone(zone).replace(tzinfo=None) != wall:
        raise ClockError(
            "start_time_local",
            f"{wall:%H:%M} does not exist on {date.isoformat()} in {zone_name}: the clocks skip it (daylight saving)",
        )
    return utc


def start_from_local(
    date: dt.date, local_h: float, zone_name: str, standard_meridian_deg: float | None, longitude_deg: float
) -> StartClock:
    """A start given on the operator's clock, in LST too."""
    meridian = site_meridian_deg(standard_meridian_deg, zone_name, longitude_deg, date)
    utc = local_to_utc(date, local_h, zone_name)
    local = utc.astimezone(time_zone(zone_name))
    lst = utc.replace(tzinfo=None) + dt.timedelta(hours=meridian / DEGREES_PER_HOUR)
    lst_h = (lst - dt.datetime.combine(lst.date(), dt.time())).total_seconds() / 3600.0
    return StartClock(
        lst_date=lst.date(),
        lst_h=lst_h,
        local_date=date,
        local_hhmm=hours_to_hhmm(local_h),
        utc_offset=format_offset(local.utcoffset().total_seconds() / 3600.0),
        standard_meridian_deg=meridian,
        timezone=zone_name,
    )


def start_from_lst(
    date: dt.date, lst_h: float, zone_name: str | None, standard_meridian_deg: float | None, longitude_deg: float
) -> StartClock:
    """A start given in LST, on the operator's clock too (the meridian's standard time without a zone)."""
    meridian = site_meridian_deg(standard_meridian_deg, zone_name, longitude_deg, date)
    lst = dt.datetime.combine(date, dt.time()) + dt.timedelta(hours=lst_h)
    utc = (lst - dt.timedelta(hours=meridian / DEGREES_PER_HOUR)).replace(tzinfo=dt.UTC)
    if zone_name is None:
        local, offset_h = lst, meridian / DEGREES_PER_HOUR
    else:
        aware = utc.astimezone(time_zone(zone_name))
        local, offset_h = aware.replace(tzinfo=None), aware.utcoffset().total_seconds() / 3600.0
    return StartClock(
        lst_date=date,
        lst_h=lst_h,
        local_date=local.date(),
        local_hhmm=f"{local:%H:%M}",
        utc_offset=format_offset(offset_h),
        standard_meridian_deg=meridian,
        timezone=zone_name,
    )


def lst_to_local_hhmm(date: dt.date, lst_h: float, zone_name: str | None, standard_meridian_deg: float) -> str:
    """A time of ``date`` in LST on the operator's clock, ``"HH:MM"`` (the LST itself without a zone)."""
    if zone_name is None:
        return hours_to_hhmm(lst_h)
    lst = dt.datetime.combine(date, dt.time()) + dt.timedelta(hours=lst_h)
    utc = (lst - dt.timedelta(hours=standard_meridian_deg / DEGREES_PER_HOUR)).replace(tzinfo=dt.UTC)
    return f"{utc.astimezone(time_zone(zone_name)) + dt.timedelta(seconds=30):%H:%M}"
