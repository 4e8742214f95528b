"""Command groups of the ``sortie`` CLI. Each module exposes ``register(subparsers)``."""

from sortie.commands import aircraft, battery, calibrate, climate, profile, reproduce, service, simulate, study

MODULES = [simulate, calibrate, profile, study, climate, reproduce, service, battery, aircraft]
