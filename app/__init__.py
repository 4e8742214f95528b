"""The Sortie service: REST API, database-backed mission queue and storage."""
