# syntax=docker/dockerfile:1
# Easel in containers. Build from the repository root (the compose file does):
#   docker build -f docker/Dockerfile --target runtime -t easel .
#   docker build -f docker/Dockerfile --target e2e -t easel-e2e .
# or the runtime image from a release build already made (no compile in the image; the context is
# the tree docker/stage-install.sh lays out):
#   docker/stage-install.sh build/release /tmp/easel-stage
#   docker build -f docker/Dockerfile --target runtime-prebuilt -t easel /tmp/easel-stage
# Stages:
#   web-modules       npm ci in clients/web (three.js for the dashboard, playwright-core for its tests)
#   build             Debian bookworm + scripts/install-deps, release build of the `easel` binary
#   runtime-base      Debian bookworm slim, only the shared libraries easel links; non-root;
#                     HEALTHCHECK on /healthz (no easel files yet)
#   runtime           runtime-base + the build stage's docker/stage-install.sh tree
#   runtime-prebuilt  runtime-base + a docker/stage-install.sh tree given as the build context
#   postgres          Debian bookworm slim + Debian's PostgreSQL 15: the job store of a fleet of
#                     nodes (compose profile fleet); HEALTHCHECK pg_isready
#   e2e               the end-to-end runner: scripts/e2e against $EASEL_URL (compose: the server service)
# The base images are build arguments, so the same file builds on Docker Hub's images (the
# defaults) or on local ones made from the Debian archive (docker/local-bases.sh; docker/README.md).
# NODE_IMAGE must be Debian bookworm with Node >= 20 (playwright-core 1.65; bookworm's nodejs is
# 18), npm, and a user `node` with uid 1000, as the official node image has.

ARG NODE_IMAGE=node:20-bookworm-slim
ARG DEBIAN_IMAGE=debian:bookworm
ARG DEBIAN_SLIM_IMAGE=debian:bookworm-slim

FROM ${NODE_IMAGE} AS web-modules
# Extra CA certificates for npm behind a TLS-inspecting proxy, as Node reads them from the host's
# environment (unset: Node's own CAs). CTest container.e2e passes the host's, mounted for RUN.
ARG NODE_EXTRA_CA_CERTS
WORKDIR /web
COPY clients/web/package.json clients/web/package-lock.json ./
RUN npm ci --no-audit --no-fund

FROM ${DEBIAN_IMAGE} AS build
SHELL ["/bin/bash", "-o", "pipefail", "-c"]
WORKDIR /src
# install-deps first, on its own layer: the package list changes less often than the sources.
COPY scripts/install-deps scripts/install-deps
# install-deps runs apt-get update and install itself (versions: the bookworm archive at build time).
RUN scripts/install-deps \
 && rm -rf /var/lib/apt/lists/*
COPY . .
COPY --from=web-modules /web/node_modules clients/web/node_modules
RUN cmake --preset release -DEASEL_BUILD_TESTS=OFF -DEASEL_BUILD_BENCH=OFF \
 && cmake --build --preset release --target easel \
 && docker/stage-install.sh build/release /opt/easel

FROM ${DEBIAN_SLIM_IMAGE} AS runtime-base
# The Debian packages of the shared libraries `easel` links (readelf -d: NEEDED; CTest
# container.e2e runs `easel --version` in the image, so a missing one fails there), and curl for
# the health check.
# hadolint ignore=DL3008
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libbullet3.24 liburdfdom-model3.0 libconsole-bridge1.0 libassimp5 libtinyxml2.6.2v5 \
      libsqlite3-0 libpq5 libopencv-core406 libopencv-imgproc406 libopencv-imgcodecs406 \
      libopencv-calib3d406 libopencv-contrib406 libopencv-videoio406 curl ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --create-home --home-dir /var/lib/easel --shell /usr/sbin/nologin easel
# The job folder the nodes of a fleet share (--jobs-dir; compose mounts one volume here in each):
# a volume new to the container takes its owner from this folder, so the server may write it.
RUN install -d -o easel -g easel /var/lib/easel-jobs
USER easel
WORKDIR /var/lib/easel
VOLUME ["/var/lib/easel"]
EXPOSE 8080
HEALTHCHECK --interval=10s --timeout=3s --start-period=10s --retries=3 \
  CMD ["curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:8080/healthz"]
ENTRYPOINT ["/opt/easel/bin/easel"]
CMD ["serve", "--arm", "sim", "--bind", "0.0.0.0", "--port", "8080", "--data-dir", "/var/lib/easel/data"]

FROM runtime-base AS runtime
COPY --from=build /opt/easel /opt/easel

# The context is a docker/stage-install.sh tree (bin/easel, share/easel/...), root-owned as in runtime.
FROM runtime-base AS runtime-prebuilt
COPY . /opt/easel

# The job store of a fleet (docs/fleet.md): bookworm's PostgreSQL, whose package would make and
# start a cluster at install; the cluster is made on the volume at the first start instead
# (docker/postgres/entrypoint.sh: Easel's role and database, scram-sha-256 over TCP).
FROM ${DEBIAN_SLIM_IMAGE} AS postgres
SHELL ["/bin/bash", "-o", "pipefail", "-c"]
# hadolint ignore=DL3008
RUN apt-get update \
 && apt-get install -y --no-install-recommends postgresql-common \
 && sed -i 's/^#\?create_main_cluster = .*/create_main_cluster = false/' /etc/postgresql-common/createcluster.conf \
 && grep -qx 'create_main_cluster = false' /etc/postgresql-common/createcluster.conf \
 && apt-get install -y --no-install-recommends postgresql-15 \
 && rm -rf /var/lib/apt/lists/* \
 && install -d -o postgres -g postgres -m 0700 /var/lib/postgresql \
 && install -d -o postgres -g postgres -m 2775 /run/postgresql
COPY docker/postgres/entrypoint.sh /usr/local/bin/easel-postgres-entrypoint
USER postgres
ENV PATH=/usr/lib/postgresql/15/bin:$PATH \
    PGDATA=/var/lib/postgresql/15/data
VOLUME ["/var/lib/postgresql"]
EXPOSE 5432
# SIGINT is PostgreSQL's fast shutdown; SIGTERM's smart one waits for every client to leave, and
# the nodes never do.
STOPSIGNAL SIGINT
# Over TCP: during the first start's set-up the server listens on its socket alone.
HEALTHCHECK --interval=5s --timeout=3s --start-period=30s --retries=3 \
  CMD ["pg_isready", "--quiet", "--host=127.0.0.1", "--port=5432"]
ENTRYPOINT ["/usr/local/bin/easel-postgres-entrypoint"]

FROM ${NODE_IMAGE} AS e2e
# Debian's chromium drives the browser test; Debian's requests + websockets serve the Python client;
# jsonschema + yaml check the pages' traffic against protocol/openapi.yaml (run-e2e.sh).
# hadolint ignore=DL3008
RUN apt-get update \
 && apt-get install -y --no-install-recommends chromium python3 python3-requests python3-websockets \
      python3-jsonschema python3-yaml \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /easel
COPY scripts/e2e scripts/e2e
COPY clients/python clients/python
COPY clients/web clients/web
COPY protocol/openapi.yaml protocol/openapi.yaml
COPY protocol/tests/check_traffic.py protocol/tests/check_traffic.py
COPY --from=web-modules /web/node_modules clients/web/node_modules
RUN mkdir -p /artifacts && chown node:node /artifacts
USER node
ENV EASEL_URL=http://server:8080 \
    EASEL_E2E_ARTIFACTS=/artifacts
ENTRYPOINT ["/easel/scripts/e2e"]
