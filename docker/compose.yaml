# Easel with the simulated arm, and the end-to-end runner against it. From the repository root:
#   docker compose -f docker/compose.yaml up -d server    # the dashboard on http://127.0.0.1:8080/
#   docker compose -f docker/compose.yaml run --rm e2e    # scripts/e2e against http://server:8080
# (podman-compose: docker/README.md.) The e2e service is in the "e2e" profile, so a plain `up`
# starts only the server. Its screenshots go to $EASEL_E2E_ARTIFACTS_DIR (default build/docker-e2e/
# of the checkout), which must be writable by uid 1000 (the image's user). EASEL_PORT (default
# 8080) is the host port of the dashboard. CTest container.e2e runs this file with podman-compose.
# Key order and quoting follow dclint's rules (tools/docker-lint, CTest lint.docker).
name: easel

services:
  e2e:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: e2e
    depends_on:
      server:
        condition: service_healthy
    volumes:
      - ${EASEL_E2E_ARTIFACTS_DIR:-../build/docker-e2e}:/artifacts
    environment:
      EASEL_E2E_ARTIFACTS: /artifacts
    command: ["http://server:8080"]
    profiles: ["e2e"]
    # Chromium needs more shared memory than Docker's 64 MB default.
    shm_size: "1gb"

  server:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: runtime
    volumes:
      - easel-data:/var/lib/easel
    ports:
      - '127.0.0.1:${EASEL_PORT:-8080}:8080'
    command: ["serve", "--arm", "sim", "--bind", "0.0.0.0", "--port", "8080", "--data-dir", "/var/lib/easel/data"]
    restart: unless-stopped
    healthcheck:
      test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:8080/healthz"]
      interval: 10s
      timeout: 3s
      start_period: 10s
      retries: 3
    # A SIGTERM lets the running job reach its next stage boundary (it resumes on the next start).
    stop_grace_period: 60s

volumes:
  easel-data:
