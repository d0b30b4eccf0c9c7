#!/usr/bin/env bash
# CTest container.e2e (label container; `make test-containers`): the images of docker/Dockerfile
# built and docker/compose.yaml run with podman and podman-compose, on base images made from the
# Debian archive (docker/local-bases.sh):
#   1. the runtime image from this build's `easel` (docker/stage-install.sh <build dir>, target
#      runtime-prebuilt: no second compile) and `easel --version` in it (its shared libraries)
#   2. the e2e image (target e2e: Node from docker/node's lock file, Debian's chromium)
#   3. compose's server, until its health check passes; it runs as a non-root user with its data
#      in the volume easel-data
#   4. compose's e2e service: scripts/e2e (the Python client paints the sample; the browser test
#      replays the recording), against http://server:8080 on the compose network
#   5. the server container removed and created again from the image: the finished jobs and the
#      bytes of their artifacts are the same (docker/tests/job_snapshot.py)
# and everything torn down (also on failure). Logs and screenshots: <artifacts dir>.
#   container_e2e.sh <build dir> <artifacts dir>
# Exit 77 (skipped) only when the container runtime cannot run here: podman absent, `podman info`
# failing, or no container starting (the message says which and why).
set -euo pipefail
build="$(cd "$1" && pwd)"
artifacts="$2"
src="$(cd "$(dirname "$0")/../.." && pwd)"
project=easel
server="${project}_server_1"
e2e_run="${project}_e2e_run"
log() { echo "container.e2e: $(date -u +%T) $*"; }
skip() { echo "container.e2e: SKIPPED: $*" >&2; exit 77; }
fail() { echo "container.e2e: FAILED: $*" >&2; exit 1; }

command -v podman >/dev/null 2>&1 || skip "podman is not installed (scripts/install-deps installs it)"
for tool in podman-compose mmdebstrap runc netavark; do
  command -v "$tool" >/dev/null 2>&1 || [ -x "/usr/lib/podman/$tool" ] ||
    fail "$tool is not installed; run scripts/install-deps"
done
# The first python3 with Debian's requests and websockets (the Python client's), as scripts/e2e picks it.
python=""
for candidate in $(type -ap python3); do
  if "$candidate" -c 'import requests, websockets' 2>/dev/null; then python="$candidate"; break; fi
done
[ -n "$python" ] || fail "no python3 with requests and websockets; run scripts/install-deps"
# shellcheck source=docker/podman-env.sh
source "$src/docker/podman-env.sh"
rm -rf "$artifacts"
mkdir -p "$artifacts/e2e"
artifacts="$(cd "$artifacts" && pwd)" # compose takes a relative host path for a volume name
if ! timeout 60 podman info >"$artifacts/podman-info.txt" 2>&1; then
  skip "podman cannot start here: $(tail -n 3 "$artifacts/podman-info.txt")"
fi

# One run at a time on this cache: the project's container, volume and network names are fixed.
exec 8>"$EASEL_CONTAINER_CACHE/container-e2e.lock"
flock -w 300 8 || fail "another container.e2e held $EASEL_CONTAINER_CACHE/container-e2e.lock for 5 min"
work="$(mktemp -d "$EASEL_CONTAINER_CACHE/work/e2e.XXXXXX")"
port="$("$python" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
export EASEL_PORT="$port" EASEL_E2E_ARTIFACTS_DIR="$artifacts/e2e"
compose() { timeout "$1" podman-compose -p "$project" -f "$src/docker/compose.yaml" "${@:2}"; }

teardown() {
  podman logs "$server" >>"$artifacts/server.log" 2>&1 || true
  podman rm -f -t 5 "$e2e_run" >/dev/null 2>&1 || true
  compose 120 down -v >>"$artifacts/teardown.log" 2>&1 || true
  # podman-compose 1.0.3's down leaves the volume when it is in use and the network always.
  podman volume rm -f "${project}_easel-data" >>"$artifacts/teardown.log" 2>&1 || true
  podman network rm -f "${project}_default" >>"$artifacts/teardown.log" 2>&1 || true
}
finish() {
  local rc=$?
  set +e
  teardown
  rm -rf "$work"
  # The screenshots were written by the e2e image's uid 1000; hand them back to whoever runs this.
  if [ "$(id -u)" -eq 0 ]; then chown -R 0:0 "$artifacts/e2e"; else podman unshare chown -R 0:0 "$artifacts/e2e"; fi
  [ "$rc" -eq 0 ] && log "passed (logs and screenshots in $artifacts)"
  [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ] && echo "container.e2e: logs in $artifacts" >&2
  exit "$rc"
}
trap finish EXIT
teardown # what an earlier run that was killed (CTest's timeout) left behind
: >"$artifacts/server.log"

# -- images ------------------------------------------------------------------------------------
log "base images (docker/local-bases.sh; log: local-bases.log)"
status=0
"$src/docker/local-bases.sh" >"$work/bases.env" 2>"$artifacts/local-bases.log" || status=$?
[ "$status" -eq 77 ] && skip "$(tail -n 5 "$artifacts/local-bases.log")"
[ "$status" -eq 0 ] || fail "docker/local-bases.sh exited $status: $(tail -n 5 "$artifacts/local-bases.log")"
build_args=()
while IFS= read -r line; do build_args+=(--build-arg "$line"); done <"$work/bases.env"
# npm in the image trusts what npm here trusts: a host behind a TLS-inspecting proxy names the
# proxy's CA in NODE_EXTRA_CA_CERTS; the file is mounted for the RUN steps only, not copied in.
if [ -n "${NODE_EXTRA_CA_CERTS:-}" ] && [ -f "$NODE_EXTRA_CA_CERTS" ]; then
  build_args+=(--volume "$NODE_EXTRA_CA_CERTS:/run/easel-extra-ca.crt:ro"
    --build-arg NODE_EXTRA_CA_CERTS=/run/easel-extra-ca.crt)
fi
sed 's/^/  /' "$work/bases.env"

image_build() { # <target> <tag> <context> <log>
  timeout 900 podman build --format docker --ignorefile "$src/docker/Dockerfile.dockerignore" \
    "${build_args[@]}" -f "$src/docker/Dockerfile" --target "$1" -t "$2" "$3" >"$artifacts/$4" 2>&1 ||
    fail "podman build --target $1 (log: $4): $(tail -n 5 "$artifacts/$4")"
}
# podman-compose 1.0.3 names a service's image <project>_<service> and, with --no-build, runs it.
# The two builds run side by side: on a cold cache both spend most of their time waiting for the
# archive and in dpkg.
log "runtime image from $build/bin/easel (target runtime-prebuilt; log: build-runtime.log) and e2e image (target e2e; log: build-e2e.log)"
"$src/docker/stage-install.sh" "$build" "$work/stage" >/dev/null
image_build runtime-prebuilt "localhost/${project}_server:latest" "$work/stage" build-runtime.log &
runtime_build=$!
image_build e2e "localhost/${project}_e2e:latest" "$src" build-e2e.log &
e2e_build=$!
status=0
wait "$runtime_build" || status=1
wait "$e2e_build" || status=1
[ "$status" -eq 0 ] || fail "an image did not build"
version="$(timeout 60 podman run --rm --entrypoint /opt/easel/bin/easel "localhost/${project}_server:latest" --version 2>"$work/version.err")" ||
  fail "easel does not start in the runtime image (a shared library missing from its package list?): $(cat "$work/version.err")"
log "images built; the image's easel: $version"
# The images these tags named before: no tag, no child (the layer cache stays).
podman image prune -f >/dev/null 2>&1 || true

# -- the server ----------------------------------------------------------------------------------
wait_healthy() { # podman runs health checks from systemd timers; without systemd, on demand here
  for _ in $(seq 1 60); do
    if timeout 10 podman healthcheck run "$server" >/dev/null 2>&1; then
      curl -fsS -o /dev/null "http://127.0.0.1:$port/healthz" ||
        fail "healthy inside the container, but http://127.0.0.1:$port/healthz (the published port) does not answer"
      return 0
    fi
    [ "$(podman inspect --format '{{.State.Running}}' "$server" 2>/dev/null)" = true ] ||
      fail "the server container stopped: $(podman logs --tail 20 "$server" 2>&1)"
    sleep 1
  done
  fail "the server's health check did not pass within 60 s: $(podman logs --tail 20 "$server" 2>&1)"
}
start_server() {
  compose 120 up -d --no-build server >>"$artifacts/compose.log" 2>&1 ||
    fail "podman-compose up server (log: compose.log)"
  wait_healthy
}
log "compose up server on 127.0.0.1:$port (log: compose.log)"
start_server
first_id="$(podman inspect --format '{{.Id}}' "$server")"
uid="$(podman exec "$server" id -u)"
[ "$uid" -ne 0 ] || fail "the server runs as root"
mounts="$(podman inspect --format '{{range .Mounts}}{{.Type}}:{{.Name}}:{{.Destination}} {{end}}' "$server")"
case " $mounts" in
  *" volume:${project}_easel-data:/var/lib/easel "*) ;;
  *) fail "the server's /var/lib/easel is not the volume ${project}_easel-data: $mounts" ;;
esac
log "server healthy, uid $uid, mounts: $mounts"

# -- the e2e service -----------------------------------------------------------------------------
# The screenshots' folder is written by the image's user node (uid 1000).
if [ "$(id -u)" -eq 0 ]; then chown 1000:1000 "$artifacts/e2e"; else podman unshare chown 1000:1000 "$artifacts/e2e"; fi
log "compose run e2e (log: e2e.log)"
# podman-compose 1.0.3 does not pass the container's exit status on, so the run container is
# named, and its status read from podman before it is removed.
compose 480 run --no-deps -T --name "$e2e_run" e2e >"$artifacts/e2e.log" 2>&1 || true
e2e_status="$(podman inspect --format '{{.State.ExitCode}}' "$e2e_run" 2>/dev/null || echo none)"
podman rm -f "$e2e_run" >/dev/null 2>&1 || true
tail -n 15 "$artifacts/e2e.log"
[ "$e2e_status" = 0 ] || fail "the e2e service exited with status $e2e_status (log: e2e.log)"

# -- the data outlives the container ---------------------------------------------------------------
"$python" "$src/docker/tests/job_snapshot.py" "http://127.0.0.1:$port" --min-jobs 2 >"$artifacts/jobs-before.json" ||
  fail "job_snapshot before the restart"
log "$(grep -c '"canvas.png"' "$artifacts/jobs-before.json") finished jobs; compose down and up (new server container)"
podman logs "$server" >"$artifacts/server.log" 2>&1 || true
compose 120 down >>"$artifacts/compose.log" 2>&1 || fail "podman-compose down (log: compose.log)"
podman volume exists "${project}_easel-data" || fail "podman-compose down removed the volume ${project}_easel-data"
start_server
[ "$(podman inspect --format '{{.Id}}' "$server")" != "$first_id" ] || fail "the server container was not replaced"
"$python" "$src/docker/tests/job_snapshot.py" "http://127.0.0.1:$port" --min-jobs 2 >"$artifacts/jobs-after.json" ||
  fail "job_snapshot after the restart"
diff -u "$artifacts/jobs-before.json" "$artifacts/jobs-after.json" >&2 ||
  fail "the jobs or their artifacts changed across the restart"
log "the same jobs and artifact bytes after the restart"
