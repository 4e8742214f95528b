"""Command groups of the ``sortie`` CLI. Each module exposes ``register(subparsers)``."""

from sortie.commands import calibrate, clouds, forecast, profile, reproduce, service, simulate, study

MODULES = [simulate, calibrate, profile, study, forecast, clouds, reproduce, service]
