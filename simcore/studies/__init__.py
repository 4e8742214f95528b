"""Studies over many missions (docs/model.md §8): start-time optimisation, yearly scans, the study groups.

- :func:`best_start` — for one date and design, the start time with the longest clear-sky flight
  or the highest success probability under clouds (common random numbers across starts);
- :func:`year_scan` — every day × start time from sunrise to sunset × α_σ, clear sky, with the
  batched engine of :mod:`simcore.studies.clear_sky_scan`;
- :mod:`simcore.studies.groups` — the study groups as shardable work (``units`` → ``compute`` →
  ``merge``) and :func:`run_group`;
- :mod:`simcore.studies.report` — figures, headline numbers and tables of the groups' answers.
"""

from simcore.studies.best_start import best_start
from simcore.studies.groups import GROUP_NAMES, GroupOptions, compute, merge, run_group, units
from simcore.studies.request import SIGMA_SHIFTS, StudyOptions, StudyRequest
from simcore.studies.year_scan import year_scan

__all__ = [
    "GROUP_NAMES",
    "SIGMA_SHIFTS",
    "GroupOptions",
    "StudyOptions",
    "StudyRequest",
    "best_start",
    "compute",
    "merge",
    "run_group",
    "units",
    "year_scan",
]
