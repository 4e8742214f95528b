"""Command groups of the ``sortie`` CLI. Each module exposes ``register(subparsers)``."""

from sortie.commands import calibrate, profile, service, simulate

MODULES = [simulate, calibrate, profile, service]
