"""Alembic migrations of the service database (``sortie db upgrade`` applies them)."""
