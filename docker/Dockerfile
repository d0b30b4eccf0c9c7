# syntax=docker/dockerfile:1
# Easel in containers. Build from the repository root (the compose file does):
#   docker build -f docker/Dockerfile --target runtime -t easel .
#   docker build -f docker/Dockerfile --target e2e -t easel-e2e .
# Stages:
#   web-modules  npm ci in clients/web (three.js for the dashboard, playwright-core for its tests)
#   build        Debian bookworm + scripts/install-deps, release build of the `easel` binary
#   runtime      Debian bookworm slim, only the shared libraries easel links, the binary and its
#                share files (docker/stage-install.sh); non-root; HEALTHCHECK on /healthz
#   e2e          the end-to-end runner: scripts/e2e against $EASEL_URL (compose: the server service)
# The Node stages use the official node image, which is Debian bookworm too: playwright-core 1.65
# needs Node >= 20 and bookworm's nodejs is 18.

ARG NODE_IMAGE=node:20-bookworm-slim

FROM ${NODE_IMAGE} AS web-modules
WORKDIR /web
COPY clients/web/package.json clients/web/package-lock.json ./
RUN npm ci --no-audit --no-fund

FROM debian:bookworm AS build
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

FROM debian:bookworm-slim AS runtime
# The Debian packages of the shared libraries `easel` links (readelf -d: NEEDED), and curl for
# the health check.
# hadolint ignore=DL3008
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libbullet3.24 liburdfdom-model3.0 libconsole-bridge1.0 libassimp5 libtinyxml2.6.2v5 \
      libsqlite3-0 libopencv-core406 libopencv-imgproc406 libopencv-imgcodecs406 \
      libopencv-calib3d406 libopencv-contrib406 curl ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --create-home --home-dir /var/lib/easel --shell /usr/sbin/nologin easel
COPY --from=build /opt/easel /opt/easel
USER easel
WORKDIR /var/lib/easel
VOLUME ["/var/lib/easel"]
EXPOSE 8080
HEALTHCHECK --interval=10s --timeout=3s --start-period=10s --retries=3 \
  CMD ["curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:8080/healthz"]
ENTRYPOINT ["/opt/easel/bin/easel"]
CMD ["serve", "--arm", "sim", "--bind", "0.0.0.0", "--port", "8080", "--data-dir", "/var/lib/easel/data"]

FROM ${NODE_IMAGE} AS e2e
# Debian's chromium drives the browser test; Debian's requests + websockets serve the Python client.
# hadolint ignore=DL3008
RUN apt-get update \
 && apt-get install -y --no-install-recommends chromium python3 python3-requests python3-websockets \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /easel
COPY scripts/e2e scripts/e2e
COPY clients/python clients/python
COPY clients/web clients/web
COPY --from=web-modules /web/node_modules clients/web/node_modules
RUN mkdir -p /artifacts && chown node:node /artifacts
USER node
ENV EASEL_URL=http://server:8080 \
    EASEL_E2E_ARTIFACTS=/artifacts
ENTRYPOINT ["/easel/scripts/e2e"]
