#!/usr/bin/env bash
# Lays out what the runtime image holds, the way `easel` finds its files
# (pipeline::find_resource: <exe>/../share/easel):
#   <dest>/bin/easel
#   <dest>/share/easel/assets/...                  (samples, studio scene and arm)
#   <dest>/share/easel/clients/web/{index.html,ui/} (the dashboard)
#   <dest>/share/easel/clients/web/node_modules/three/{build,examples/jsm,LICENSE,package.json}
# Usage: docker/stage-install.sh <build dir> <dest>. Used by docker/Dockerfile; runnable without
# Docker to check the layout.
set -euo pipefail
build="$1"
dest="$2"
src="$(cd "$(dirname "$0")/.." && pwd)"
three="$src/clients/web/node_modules/three"
[ -x "$build/bin/easel" ] || { echo "stage-install: $build/bin/easel is missing" >&2; exit 1; }
[ -f "$three/build/three.module.js" ] || { echo "stage-install: $three is missing (npm ci in clients/web)" >&2; exit 1; }

share="$dest/share/easel"
mkdir -p "$dest/bin" "$share/clients/web/node_modules/three/build" "$share/clients/web/node_modules/three/examples"
install -m 0755 "$build/bin/easel" "$dest/bin/easel"
cp -R "$src/assets" "$share/"
cp "$src/clients/web/index.html" "$share/clients/web/"
cp -R "$src/clients/web/ui" "$share/clients/web/"
cp "$three/build/three.module.js" "$three/build/three.core.js" "$share/clients/web/node_modules/three/build/"
cp -R "$three/examples/jsm" "$share/clients/web/node_modules/three/examples/"
cp "$three/LICENSE" "$three/package.json" "$share/clients/web/node_modules/three/"
echo "stage-install: $(find "$dest" -type f | wc -l) files in $dest"
