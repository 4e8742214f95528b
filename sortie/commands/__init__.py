"""Command groups of the ``sortie`` CLI. Each module exposes ``register(subparsers)``."""

from sortie.commands import (
    aircraft,
    battery,
    calibrate,
    climate,
    clouds,
    forecast,
    profile,
    reproduce,
    service,
    simulate,
    study,
)

MODULES = [simulate, calibrate, profile, study, climate, forecast, clouds, reproduce, service, battery, aircraft]
