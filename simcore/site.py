"""What the site itself tells without a record: its elevation and its monthly Linke turbidity.

Both come from data that pvlib ships (no download): ``pvlib.location.lookup_altitude`` (a global
elevation map) and ``pvlib.clearsky.lookup_linke_turbidity`` (the monthly Linke turbidity
climatology of Remund et al. 2003, SoDa, on a 1/12° grid). docs/model.md §4.1.

pvlib (and pandas with it) is imported on first use only: the requests that name a record with a
τ table never need it.
"""

from __future__ import annotations

import datetime as dt
from functools import cache

import numpy as np


@cache
def elevation_m(latitude_deg: float, longitude_deg: float) -> float:
    """Ground elevation of the site above sea level [m], from pvlib's bundled map (0 at sea)."""
    from pvlib.location import lookup_altitude

    return float(lookup_altitude(latitude_deg, longitude_deg))


@cache
def linke_turbidity_monthly(latitude_deg: float, longitude_deg: float) -> tuple[float, ...]:
    """The site's Linke turbidity T_L (air mass 2) for each month, January first [-].

    pvlib's climatology holds one value per month; :func:`simcore.climate.mid_month_interp` places
    them at mid-month as pvlib's own interpolation does.
    """
    import pandas as pd
    from pvlib.clearsky import lookup_linke_turbidity

    mid_month = pd.DatetimeIndex([dt.datetime(2001, month, 15) for month in range(1, 13)])
    values = lookup_linke_turbidity(mid_month, latitude_deg, longitude_deg, interp_turbidity=False)
    return tuple(float(v) for v in np.asarray(values, dtype=float))
