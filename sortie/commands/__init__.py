"""Command groups of the ``sortie`` CLI. Each module exposes ``register(subparsers)``."""

from sortie.commands import aircraft, battery, calibrate, profile, reproduce, service, simulate, study

MODULES = [simulate, calibrate, profile, study, reproduce, service, battery, aircraft]
