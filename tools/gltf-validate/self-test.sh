#!/usr/bin/env bash
# Checks that validate.sh fails on a broken glTF, so the recorder tests' "0 errors" means something.
# Exit 77 (CTest: skipped) when the validator is not installed.
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
# A node pointing at a mesh that does not exist, and an accessor without its buffer view.
cat >"$tmp/broken.gltf" <<'JSON'
{"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 3}],
 "accessors": [{"bufferView": 7, "componentType": 5126, "count": 1, "type": "VEC3"}]}
JSON
"$here/validate.sh" "$tmp/broken.gltf" >"$tmp/report.json" 2>&1
rc=$?
if [ $rc -eq 77 ]; then cat "$tmp/report.json"; exit 77; fi
if [ $rc -ne 1 ]; then
  echo "gltf-validate self-test: expected exit 1 for a broken file, got $rc" >&2
  cat "$tmp/report.json" >&2
  exit 1
fi
grep -q '"numErrors"' "$tmp/report.json" || { echo "no report printed" >&2; exit 1; }
echo "gltf-validate self-test: broken file rejected"
