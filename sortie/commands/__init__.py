"""Command groups of the ``sortie`` CLI. Each module exposes ``register(subparsers)``."""

from sortie.commands import calibrate, service, simulate

MODULES = [simulate, calibrate, service]
