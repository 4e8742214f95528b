"""The time zone of a site from its coordinates, offline (the ``timezonefinder`` package's boundary data).

The dashboard fills ``location.timezone`` in from the latitude and longitude with it; the model
itself never guesses a zone (docs/model.md §4.5).
"""

from __future__ import annotations

from functools import cache
from typing import Any


@cache
def _finder() -> Any:
    from timezonefinder import TimezoneFinder

    return TimezoneFinder()


def zone_at(latitude_deg: float, longitude_deg: float) -> str | None:
    """The IANA zone at a point (``Etc/GMT±n`` at sea), None where the boundary data has none."""
    return _finder().timezone_at(lng=longitude_deg, lat=latitude_deg)
