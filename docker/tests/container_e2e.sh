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
#   6. compose's fleet profile (image target postgres: Debian's PostgreSQL): postgres healthy, as
#      a non-root user, the role's password stored as SCRAM and a wrong one refused over the compose
#      network; two nodes with simulated arms on it (their own data volumes, one shared job
#      volume) healthy; docker/tests/fleet_check.py against both published ports (jobs submitted
#      to one run on both, each node lists both, a job asked of node-b is reported by node-a as
#      run on node-b); then compose's fleet-e2e service (scripts/e2e against node-a)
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
postgres="${project}_postgres_1"
node_a="${project}_node-a_1"
node_b="${project}_node-b_1"
fleet_e2e_run="${project}_fleet-e2e_run"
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
mkdir -p "$artifacts/e2e" "$artifacts/fleet-e2e"
artifacts="$(cd "$artifacts" && pwd)" # compose takes a relative host path for a volume name
if ! timeout 60 podman info >"$artifacts/podman-info.txt" 2>&1; then
  skip "podman cannot start here: $(tail -n 3 "$artifacts/podman-info.txt")"
fi

# One run at a time on this cache: the project's container, volume and network names are fixed.
exec 8>"$EASEL_CONTAINER_CACHE/container-e2e.lock"
flock -w 300 8 || fail "another container.e2e held $EASEL_CONTAINER_CACHE/container-e2e.lock for 5 min"
work="$(mktemp -d "$EASEL_CONTAINER_CACHE/work/e2e.XXXXXX")"
# Three free ports at once (all bound before any is released, so they differ): the server's, and
# the two fleet nodes'.
read -r port port_a port_b < <("$python" -c '
import socket
socks = [socket.socket() for _ in range(3)]
for s in socks: s.bind(("127.0.0.1", 0))
print(*(s.getsockname()[1] for s in socks))')
[ -n "$port_b" ] || fail "no free ports for the server and the fleet's nodes"
export EASEL_PORT="$port" EASEL_E2E_ARTIFACTS_DIR="$artifacts/e2e"
export EASEL_NODE_A_PORT="$port_a" EASEL_NODE_B_PORT="$port_b" EASEL_FLEET_E2E_ARTIFACTS_DIR="$artifacts/fleet-e2e"
# Not the compose file's default, so the test shows the variable reaching both the database and
# the nodes.
EASEL_DB_PASSWORD="$(head -c 12 /dev/urandom | od -An -tx1 | tr -d ' \n')"
export EASEL_DB_PASSWORD
compose() { timeout "$1" podman-compose -p "$project" -f "$src/docker/compose.yaml" "${@:2}"; }

teardown() {
  podman logs "$server" >>"$artifacts/server.log" 2>&1 || true
  for service in postgres node-a node-b; do
    podman logs "${project}_${service}_1" >>"$artifacts/$service.log" 2>&1 || true
  done
  podman rm -f -t 5 "$e2e_run" "$fleet_e2e_run" >/dev/null 2>&1 || true
  compose 120 down -v >>"$artifacts/teardown.log" 2>&1 || true
  # podman-compose 1.0.3's down leaves a volume when it is in use and the network always.
  for volume in easel-data postgres-data node-a-data node-b-data fleet-jobs; do
    podman volume rm -f "${project}_$volume" >>"$artifacts/teardown.log" 2>&1 || true
  done
  podman network rm -f "${project}_default" >>"$artifacts/teardown.log" 2>&1 || true
}
finish() {
  local rc=$?
  set +e
  teardown
  rm -rf "$work"
  # The screenshots were written by the e2e image's uid 1000; hand them back to whoever runs this.
  if [ "$(id -u)" -eq 0 ]; then
    chown -R 0:0 "$artifacts/e2e" "$artifacts/fleet-e2e"
  else
    podman unshare chown -R 0:0 "$artifacts/e2e" "$artifacts/fleet-e2e"
  fi
  [ "$rc" -eq 0 ] && log "passed (logs and screenshots in $artifacts)"
  [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ] && echo "container.e2e: logs in $artifacts" >&2
  exit "$rc"
}
trap finish EXIT
teardown # what an earlier run that was killed (CTest's timeout) left behind
for log_name in server postgres node-a node-b; do : >"$artifacts/$log_name.log"; done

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
# The builds run side by side: on a cold cache they spend most of their time waiting for the
# archive and in dpkg.
log "runtime image from $build/bin/easel (target runtime-prebuilt; log: build-runtime.log), e2e image (target e2e; log: build-e2e.log), postgres image (target postgres; log: build-postgres.log)"
"$src/docker/stage-install.sh" "$build" "$work/stage" >/dev/null
image_build runtime-prebuilt "localhost/${project}_server:latest" "$work/stage" build-runtime.log &
runtime_build=$!
image_build e2e "localhost/${project}_e2e:latest" "$src" build-e2e.log &
e2e_build=$!
image_build postgres "localhost/${project}_postgres:latest" "$src" build-postgres.log &
postgres_build=$!
status=0
wait "$runtime_build" || status=1
wait "$e2e_build" || status=1
wait "$postgres_build" || status=1
[ "$status" -eq 0 ] || fail "an image did not build"
# The fleet's services are built from the same targets as the server and e2e.
podman tag "localhost/${project}_server:latest" "localhost/${project}_node-a:latest" "localhost/${project}_node-b:latest"
podman tag "localhost/${project}_e2e:latest" "localhost/${project}_fleet-e2e:latest"
version="$(timeout 60 podman run --rm --entrypoint /opt/easel/bin/easel "localhost/${project}_server:latest" --version 2>"$work/version.err")" ||
  fail "easel does not start in the runtime image (a shared library missing from its package list?): $(cat "$work/version.err")"
log "images built; the image's easel: $version"
# The images these tags named before: no tag, no child (the layer cache stays).
podman image prune -f >/dev/null 2>&1 || true

# -- the server ----------------------------------------------------------------------------------
wait_healthy() { # <container> [<host port of /healthz>]
  # podman runs health checks from systemd timers; without systemd, on demand here.
  for _ in $(seq 1 60); do
    if timeout 10 podman healthcheck run "$1" >/dev/null 2>&1; then
      if [ -n "${2:-}" ]; then
        curl -fsS -o /dev/null "http://127.0.0.1:$2/healthz" ||
          fail "$1 is healthy inside its container, but http://127.0.0.1:$2/healthz (the published port) does not answer"
      fi
      return 0
    fi
    [ "$(podman inspect --format '{{.State.Running}}' "$1" 2>/dev/null)" = true ] ||
      fail "the container $1 stopped: $(podman logs --tail 20 "$1" 2>&1)"
    sleep 1
  done
  fail "the health check of $1 did not pass within 60 s: $(podman logs --tail 20 "$1" 2>&1)"
}
start_server() {
  compose 120 up -d --no-build server >>"$artifacts/compose.log" 2>&1 ||
    fail "podman-compose up server (log: compose.log)"
  wait_healthy "$server" "$port"
}
mounts_of() { podman inspect --format '{{range .Mounts}}{{.Type}}:{{.Name}}:{{.Destination}} {{end}}' "$1"; }
log "compose up server on 127.0.0.1:$port (log: compose.log)"
start_server
first_id="$(podman inspect --format '{{.Id}}' "$server")"
uid="$(podman exec "$server" id -u)"
[ "$uid" -ne 0 ] || fail "the server runs as root"
mounts="$(mounts_of "$server")"
case " $mounts" in
  *" volume:${project}_easel-data:/var/lib/easel "*) ;;
  *) fail "the server's /var/lib/easel is not the volume ${project}_easel-data: $mounts" ;;
esac
log "server healthy, uid $uid, mounts: $mounts"

# -- the e2e service -----------------------------------------------------------------------------
# The screenshots' folder is written by the image's user node (uid 1000).
if [ "$(id -u)" -eq 0 ]; then
  chown 1000:1000 "$artifacts/e2e" "$artifacts/fleet-e2e"
else
  podman unshare chown 1000:1000 "$artifacts/e2e" "$artifacts/fleet-e2e"
fi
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

# -- the fleet profile: PostgreSQL and two nodes -------------------------------------------------
podman logs "$server" >"$artifacts/server.log" 2>&1 || true
compose 120 down >>"$artifacts/compose.log" 2>&1 || fail "podman-compose down (log: compose.log)"
# podman-compose 1.0.3 ignores depends_on's conditions: postgres first, healthy, then the nodes
# (which exit when the store cannot be reached).
log "compose up postgres (log: compose.log)"
compose 120 up -d --no-build postgres >>"$artifacts/compose.log" 2>&1 || fail "podman-compose up postgres (log: compose.log)"
wait_healthy "$postgres"
pg_uid="$(podman exec "$postgres" id -u)"
[ "$pg_uid" -ne 0 ] || fail "postgres runs as root"
case " $(mounts_of "$postgres")" in
  *" volume:${project}_postgres-data:/var/lib/postgresql "*) ;;
  *) fail "postgres's /var/lib/postgresql is not the volume ${project}_postgres-data: $(mounts_of "$postgres")" ;;
esac
stored="$(podman exec "$postgres" psql -d easel -Atc "SELECT left(rolpassword, 14) FROM pg_authid WHERE rolname = 'easel'" 2>&1)" ||
  fail "psql in the postgres container: $stored"
[ "$stored" = 'SCRAM-SHA-256$' ] || fail "the role easel's password is not stored as SCRAM-SHA-256: '$stored'"
# From another container on the compose network, as the nodes connect: the right password is
# accepted (so the refusal below is the password's, not the network's), a wrong one refused.
psql_from_network() { # <password>; psql's error on stderr
  timeout 60 podman run --rm --no-healthcheck --network "${project}_default" --entrypoint psql \
    "localhost/${project}_postgres:latest" "postgresql://easel:$1@postgres:5432/easel" -Atc 'SELECT current_user'
}
who="$(psql_from_network "$EASEL_DB_PASSWORD" 2>"$work/psql.err")" ||
  fail "the role easel cannot connect over the compose network: $(cat "$work/psql.err")"
[ "$who" = easel ] || fail "connected over the compose network as '$who', not easel"
if refused="$(psql_from_network "not-$EASEL_DB_PASSWORD" 2>&1)"; then
  fail "a wrong password was accepted over the compose network"
fi
case "$refused" in
  *"password authentication failed"*) ;;
  *) fail "a wrong password was refused, but not for the password: $refused" ;;
esac
log "postgres healthy, uid $pg_uid, password stored as SCRAM, a wrong one refused over the network"

log "compose up node-a (127.0.0.1:$port_a) and node-b (127.0.0.1:$port_b) (logs: node-a.log, node-b.log)"
compose 120 up -d --no-build node-a node-b >>"$artifacts/compose.log" 2>&1 || fail "podman-compose up node-a node-b (log: compose.log)"
wait_healthy "$node_a" "$port_a"
wait_healthy "$node_b" "$port_b"
for node in node-a node-b; do
  container="${project}_${node}_1"
  node_mounts="$(mounts_of "$container")"
  for expected in "volume:${project}_${node}-data:/var/lib/easel" "volume:${project}_fleet-jobs:/var/lib/easel-jobs"; do
    case " $node_mounts" in
      *" $expected "*) ;;
      *) fail "$node does not mount $expected: $node_mounts" ;;
    esac
  done
done
log "both nodes healthy; fleet_check.py (log: fleet-check.log)"
"$python" "$src/docker/tests/fleet_check.py" "http://127.0.0.1:$port_a" "http://127.0.0.1:$port_b" --jobs 4 \
  >"$artifacts/fleet-check.log" 2>&1 || { cat "$artifacts/fleet-check.log" >&2; fail "fleet_check.py (log: fleet-check.log)"; }
sed 's/^/  /' "$artifacts/fleet-check.log"

log "compose run fleet-e2e against node-a (log: fleet-e2e.log)"
compose 480 run --no-deps -T --name "$fleet_e2e_run" fleet-e2e >"$artifacts/fleet-e2e.log" 2>&1 || true
fleet_e2e_status="$(podman inspect --format '{{.State.ExitCode}}' "$fleet_e2e_run" 2>/dev/null || echo none)"
podman rm -f "$fleet_e2e_run" >/dev/null 2>&1 || true
tail -n 5 "$artifacts/fleet-e2e.log"
[ "$fleet_e2e_status" = 0 ] || fail "the fleet-e2e service exited with status $fleet_e2e_status (log: fleet-e2e.log)"
log "the fleet: both nodes ran jobs of one store, and scripts/e2e passed against node-a"
