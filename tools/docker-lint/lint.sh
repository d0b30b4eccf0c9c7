#!/usr/bin/env bash
# Lints docker/Dockerfile and docker/compose.yaml with the npm linters pinned here:
#   dockerfile-utils lint  the Dockerfile checks of the VS Code Docker language server
#   dclint                 the compose file against the compose-spec JSON schema (ajv; the schema
#                          ships in the dclint package) plus dclint's rules, warnings are errors
# and the shell scripts around them with shellcheck when it is installed (Debian package).
# First it checks that each linter rejects a broken file, so a clean result means something.
# Exit 77 (CTest: skipped) when node or the npm packages are absent (scripts/install-deps runs
# `npm ci` here).
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
bin="$here/node_modules/.bin"
if ! command -v node >/dev/null 2>&1; then
  echo "docker-lint: node is absent; install nodejs and run scripts/install-deps" >&2
  exit 77
fi
if [ ! -x "$bin/dockerfile-utils" ] || [ ! -x "$bin/dclint" ]; then
  echo "docker-lint: tools/docker-lint/node_modules is absent; run scripts/install-deps (npm ci there)" >&2
  exit 77
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
failed=0

# Self-test: an invalid port and a misspelt compose key must be reported.
printf 'FROM debian:bookworm-slim\nEXPOSE eighty\n' >"$tmp/Dockerfile"
printf 'services:\n  server:\n    image: easel\n    restrat: always\n' >"$tmp/compose.yaml"
if "$bin/dockerfile-utils" lint "$tmp/Dockerfile" >"$tmp/out" 2>&1; then
  echo "docker-lint: dockerfile-utils accepted a Dockerfile with EXPOSE eighty" >&2
  failed=1
fi
if "$bin/dclint" --color=false "$tmp/compose.yaml" >"$tmp/out" 2>&1 || ! grep -q invalid-schema "$tmp/out"; then
  echo "docker-lint: dclint did not reject a compose file with an unknown key:" >&2
  cat "$tmp/out" >&2
  failed=1
fi

echo "docker-lint: dockerfile-utils lint docker/Dockerfile"
"$bin/dockerfile-utils" lint "$root/docker/Dockerfile" || failed=1
echo "docker-lint: dclint docker/compose.yaml"
"$bin/dclint" --color=false --max-warnings 0 "$root/docker/compose.yaml" || failed=1
if command -v shellcheck >/dev/null 2>&1; then
  echo "docker-lint: shellcheck on the e2e, staging and container-test scripts"
  (cd "$root" && shellcheck -x "$root/scripts/e2e" "$root/docker/stage-install.sh" "$here/lint.sh" \
    "$root/clients/web/tests/e2e_local_server.sh" "$root/docker/local-bases.sh" \
    "$root/docker/podman-env.sh" "$root/docker/tests/container_e2e.sh" \
    "$root/docker/postgres/entrypoint.sh") || failed=1
else
  echo "docker-lint: shellcheck is absent; the shell scripts were not checked" >&2
fi
[ "$failed" -eq 0 ] && echo "docker-lint: clean"
exit "$failed"
