# One image for the API (with the dashboard) and the workers; docker-compose.yml runs both.
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    SORTIE_PROFILE_CACHE=/var/cache/sortie/profiles

WORKDIR /srv/sortie
COPY pyproject.toml README.md ./
COPY simcore ./simcore
COPY sortie ./sortie
COPY app ./app
COPY worker ./worker
COPY migrations ./migrations
RUN pip install . \
    && useradd --create-home --uid 10001 sortie \
    && mkdir -p /var/cache/sortie/profiles \
    && chown -R sortie /var/cache/sortie

USER sortie
EXPOSE 8000
CMD ["sortie", "serve", "--host", "0.0.0.0", "--port", "8000"]
