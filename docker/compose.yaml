# Easel with the simulated arm, and the end-to-end runner against it. From the repository root:
#   docker compose -f docker/compose.yaml up -d server    # the dashboard on http://127.0.0.1:8080/
#   docker compose -f docker/compose.yaml run --rm e2e    # scripts/e2e against http://server:8080
# (podman-compose: docker/README.md.) The e2e service is in the "e2e" profile, so a plain `up`
# starts only the server. Its screenshots go to $EASEL_E2E_ARTIFACTS_DIR (default build/docker-e2e/
# of the checkout), which must be writable by uid 1000 (the image's user). EASEL_PORT (default
# 8080) is the host port of the dashboard. CTest container.e2e runs this file with podman-compose.
#
# The "fleet" profile: two nodes sharing one PostgreSQL job store and one job folder (docs/fleet.md),
#   docker compose -f docker/compose.yaml --profile fleet up -d node-a node-b   # :8081 and :8082
#   docker compose -f docker/compose.yaml --profile fleet run --rm fleet-e2e     # scripts/e2e against node-a
# postgres is Debian's PostgreSQL (the Dockerfile's postgres stage), not published on the host; its
# role's password is EASEL_DB_PASSWORD (the default is for a local try only), which the nodes
# hand libpq as PGPASSWORD, so their --store URI carries none. Each node has its own data volume and
# both mount fleet-jobs as --jobs-dir; EASEL_NODE_A_PORT and EASEL_NODE_B_PORT (defaults 8081,
# 8082) are their host ports. A node exits when the store cannot be reached, so it waits for
# postgres to be healthy, and restarts.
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

  fleet-e2e:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: e2e
    depends_on:
      node-a:
        condition: service_healthy
      node-b:
        condition: service_healthy
    volumes:
      - ${EASEL_FLEET_E2E_ARTIFACTS_DIR:-../build/docker-fleet-e2e}:/artifacts
    environment:
      EASEL_E2E_ARTIFACTS: /artifacts
    command: ["http://node-a:8080"]
    profiles: ["fleet"]
    shm_size: "1gb"

  node-a:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: runtime
    depends_on:
      postgres:
        condition: service_healthy
    volumes:
      - node-a-data:/var/lib/easel
      - fleet-jobs:/var/lib/easel-jobs
    environment:
      PGPASSWORD: ${EASEL_DB_PASSWORD:-easel-fleet}
    ports:
      - '127.0.0.1:${EASEL_NODE_A_PORT:-8081}:8080'
    command: ["serve", "--arm", "sim", "--bind", "0.0.0.0", "--port", "8080", "--data-dir", "/var/lib/easel/data",
              "--jobs-dir", "/var/lib/easel-jobs", "--store", "postgresql://easel@postgres:5432/easel", "--node", "node-a",
              "--advertise", "node-a:8080"]
    restart: unless-stopped
    healthcheck:
      test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:8080/healthz"]
      interval: 10s
      timeout: 3s
      start_period: 10s
      retries: 3
    profiles: ["fleet"]
    stop_grace_period: 60s

  node-b:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: runtime
    depends_on:
      postgres:
        condition: service_healthy
    volumes:
      - node-b-data:/var/lib/easel
      - fleet-jobs:/var/lib/easel-jobs
    environment:
      PGPASSWORD: ${EASEL_DB_PASSWORD:-easel-fleet}
    ports:
      - '127.0.0.1:${EASEL_NODE_B_PORT:-8082}:8080'
    command: ["serve", "--arm", "sim", "--bind", "0.0.0.0", "--port", "8080", "--data-dir", "/var/lib/easel/data",
              "--jobs-dir", "/var/lib/easel-jobs", "--store", "postgresql://easel@postgres:5432/easel", "--node", "node-b",
              "--advertise", "node-b:8080"]
    restart: unless-stopped
    healthcheck:
      test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:8080/healthz"]
      interval: 10s
      timeout: 3s
      start_period: 10s
      retries: 3
    profiles: ["fleet"]
    stop_grace_period: 60s

  postgres:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: postgres
    volumes:
      - postgres-data:/var/lib/postgresql
    environment:
      EASEL_DB_PASSWORD: ${EASEL_DB_PASSWORD:-easel-fleet}
    restart: unless-stopped
    healthcheck:
      test: ["CMD", "pg_isready", "--quiet", "--host=127.0.0.1", "--port=5432"]
      interval: 5s
      timeout: 3s
      start_period: 30s
      retries: 3
    profiles: ["fleet"]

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
  fleet-jobs:
  node-a-data:
  node-b-data:
  postgres-data:
