# Sortie on PostgreSQL 16: the API (and dashboard) on port 8000, and workers that scale out.
#
#   export SORTIE_API_KEYS=$(python -c "import secrets; print(secrets.token_hex(16))")
#   docker compose up --build --scale worker=4
#
# The API listens on all interfaces inside its container, so it requires API keys for writes.
name: sortie

x-sortie: &sortie
  build: .
  image: sortie:latest
  restart: unless-stopped
  environment: &environment
    SORTIE_DATABASE_URL: postgresql://sortie:${POSTGRES_PASSWORD:-sortie}@db:5432/sortie
  volumes:
    - profiles:/var/cache/sortie  # flight profiles computed once, shared by every worker
  depends_on:
    db:
      condition: service_healthy

services:
  db:
    image: postgres:16
    restart: unless-stopped
    environment:
      POSTGRES_USER: sortie
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:-sortie}
      POSTGRES_DB: sortie
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U sortie -d sortie"]
      interval: 5s
      timeout: 5s
      retries: 12

  api:
    <<: *sortie
    command: ["sortie", "serve", "--host", "0.0.0.0", "--port", "8000", "--workers", "0"]
    environment:
      <<: *environment
      SORTIE_API_KEYS: ${SORTIE_API_KEYS:?set SORTIE_API_KEYS to one or more comma-separated keys}
    ports:
      - "8000:8000"
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/healthz', timeout=3)"]
      interval: 10s
      timeout: 5s
      retries: 6

  worker:
    <<: *sortie
    command: ["sortie", "worker", "--concurrency", "1"]
    # SIGTERM lets a worker finish its shard within SORTIE_SHUTDOWN_GRACE_S, or hand it back.
    stop_grace_period: 30s

volumes:
  pgdata:
  profiles:
