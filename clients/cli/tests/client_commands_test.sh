#!/usr/bin/env bash
# `easel submit / watch / get / pause / resume / cancel` against a live `easel serve`.
# Usage: client_commands_test.sh <easel binary> <source dir>
set -euo pipefail
easel="$1"
src="$2"
source "$src/tests/support/live_server.sh"
start_live_server "$easel"
cd "$LIVE_DIR"
fail() { echo "FAIL: $*" >&2; exit 1; }
echo '{"paint": {"rounds": 0}}' > params.json

# Submit the sample; stdout is the job id alone.
id="$("$easel" submit --sample vase --params params.json --server "$EASEL_URL")"
[[ "$id" =~ ^[0-9a-f]{32}$ ]] || fail "submit printed '$id', not a job id"
state="$("$easel" pause "$id" --server "$EASEL_URL")"
[[ "$state" == paused* || "$state" == "running (pause requested)" ]] || fail "pause: '$state'"
# The job takes a few seconds once resumed: watch attaches while it is held (in the queue, or at
# the checkpoint after ingest: the pause can land before the job starts), shows that it is held
# and what it did so far, and then follows it live to the end.
"$easel" watch "$id" --server "$EASEL_URL" 2>watch.log &
watcher=$!
for _ in $(seq 100); do grep -q "ingest\|paused" watch.log && break; sleep 0.1; done
grep -q "ingest\|paused" watch.log || fail "watch showed nothing of the held job: $(cat watch.log)"
"$easel" resume "$id" --server "$EASEL_URL" >/dev/null
wait "$watcher" || fail "watch exited $? ($(tail -3 watch.log))"
grep -q "ingest" watch.log || fail "watch did not show the job's first stage: $(cat watch.log)"
grep -q "succeeded" watch.log || fail "watch did not report success"
grep -q "paint" watch.log || fail "watch showed no progress of the paint stage: $(cat watch.log)"

"$easel" get "$id" canvas.png -o out.png --server "$EASEL_URL" 2>/dev/null
[ "$(head -c 8 out.png | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || fail "out.png is not a PNG"
"$easel" get "$id" manifest.json -o - --server "$EASEL_URL" | grep -q '"state": *"succeeded"' ||
  fail "manifest.json on stdout does not say succeeded"

# Errors: the server's problem detail, a non-zero exit.
set +e
"$easel" cancel "$id" --server "$EASEL_URL" 2>err.log; rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q "409" err.log || fail "cancel of a finished job: exit $rc, $(cat err.log)"
set +e
"$easel" submit --sample teapot --server "$EASEL_URL" 2>err.log; rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q "sample: no sample named 'teapot'" err.log ||
  fail "unknown sample: exit $rc, $(cat err.log)"
set +e
"$easel" get "$id" no-such.png --server "$EASEL_URL" 2>err.log; rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q "404" err.log || fail "missing artifact: exit $rc, $(cat err.log)"

# Where to paint: a kind of arm no server of this store has is refused, naming the field; the
# kind it has (the 2D paint model) is accepted.
set +e
"$easel" submit --sample vase --arm ur --server "$EASEL_URL" 2>err.log; rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q "arm" err.log && grep -q "422" err.log ||
  fail "submit --arm ur to a server without one: exit $rc, $(cat err.log)"
id3="$("$easel" submit --sample vase --params params.json --arm model --server "$EASEL_URL")"
"$easel" cancel "$id3" --server "$EASEL_URL" >/dev/null

# A cancelled job: watch exits 3.
id2="$("$easel" submit --sample vase --params params.json --server "$EASEL_URL")"
"$easel" cancel "$id2" --server "$EASEL_URL" >/dev/null
set +e
"$easel" watch "$id2" --server "$EASEL_URL" 2>watch2.log; rc=$?
set -e
[ "$rc" -eq 3 ] || fail "watch of a cancelled job exited $rc ($(tail -2 watch2.log))"

# No server there: a clear error.
set +e
"$easel" watch "$id" --server http://127.0.0.1:1 2>err.log; rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q "cannot reach the server" err.log || fail "no server: exit $rc"
# A bad serve option: the flag is named and nothing is served.
for nice in 20 -1 x; do
  set +e
  "$easel" serve --port 0 --data-dir "$LIVE_DIR/unused" --worker-nice "$nice" 2>err.log; rc=$?
  set -e
  [ "$rc" -ne 0 ] && grep -q -- "--worker-nice" err.log ||
    fail "serve --worker-nice $nice: exit $rc, $(cat err.log)"
done
# Configuration from `easel --config FILE` ([serve] section) and the environment (EASEL_<FLAG>):
# the command line wins over the file, the file over the environment.
serve_line() { # prints the "serving on" line of an `easel ... serve` started with "$@", then stops it
  "$easel" "$@" >serve.log 2>&1 &
  local pid=$! i
  for i in $(seq 1 300); do
    grep -q "serving on" serve.log && break
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  kill "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  grep "serving on" serve.log || true
}
printf '[serve]\nport = 0\ndata-dir = "%s"\n' "$LIVE_DIR/from-config" >serve.toml
serve_line --config serve.toml serve | grep -q "data in $LIVE_DIR/from-config)" ||
  fail "the config file's data-dir was not used: $(cat serve.log)"
EASEL_DATA_DIR="$LIVE_DIR/from-env" serve_line serve --port 0 | grep -q "data in $LIVE_DIR/from-env)" ||
  fail "EASEL_DATA_DIR was not used: $(cat serve.log)"
serve_line --config serve.toml serve --data-dir "$LIVE_DIR/from-cli" |
  grep -q "data in $LIVE_DIR/from-cli)" || fail "the command line did not win: $(cat serve.log)"
# A "no-" flag from the environment switches the feature off (EASEL_NO_DASHBOARD=1).
EASEL_NO_DASHBOARD=1 "$easel" serve --port 0 --data-dir "$LIVE_DIR/no-dashboard" >nd.log 2>&1 &
nd_pid=$!
for _ in $(seq 1 300); do grep -q "serving on" nd.log && break; sleep 0.1; done
nd_url="$(grep -o 'http://[^/ ]*' nd.log | head -1)"
nd_page="$(curl -s "$nd_url/" || true)"
kill "$nd_pid" 2>/dev/null || true
wait "$nd_pid" 2>/dev/null || true
case "$nd_page" in
  *"<h1>Easel server</h1>"*) ;;
  *) fail "EASEL_NO_DASHBOARD=1 still served the dashboard: $(head -c 200 <<<"$nd_page")" ;;
esac
printf '[serve]\nport = 0\ncolour = 3\n' >bad.toml
set +e
"$easel" --config bad.toml serve 2>err.log; rc=$?
set -e
[ "$rc" -ne 0 ] && grep -q "serve.colour" err.log || fail "unknown config key: exit $rc, $(cat err.log)"
echo "client commands: all checks passed"
