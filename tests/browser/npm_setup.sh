#!/usr/bin/env bash
# npm_setup.sh DIR: installs the npm modules of tests/browser/package.json (CesiumJS,
# playwright-core, gltf-validator; pinned versions) into DIR/node_modules from the npm
# registry, unless they are already there at those versions. No npm: exit 1 (the
# glTF / 3D Tiles tests must fail, not skip, where their tools are missing).
set -euo pipefail
DIR=$1
HERE=$(cd "$(dirname "$0")" && pwd)
if ! command -v npm >/dev/null 2>&1 || ! command -v node >/dev/null 2>&1; then
  echo "npm_setup: node/npm not found (scripts/install-deps.sh installs them)"; exit 1
fi
mkdir -p "$DIR"
cp "$HERE/package.json" "$DIR/package.json"
# Every pinned dependency present at its version: nothing to do.
if node -e '
  const fs = require("fs"), path = require("path");
  const want = require(path.resolve(process.argv[1], "package.json")).dependencies;
  for (const [name, v] of Object.entries(want)) {
    const p = path.resolve(process.argv[1], "node_modules", name, "package.json");
    if (!fs.existsSync(p) || JSON.parse(fs.readFileSync(p)).version !== v) process.exit(1);
  }' "$DIR"; then
  echo "npm_setup: modules present in $DIR/node_modules"; exit 0
fi
echo "npm_setup: installing $(node -p 'Object.entries(require(process.argv[1]).dependencies).map(([n,v])=>n+"@"+v).join(" ")' "$DIR/package.json") into $DIR"
# Cesium's package asks for a newer node than Debian's; only its prebuilt browser
# bundle is used (served to Chromium), so the engine check is not enforced.
npm install --prefix "$DIR" --no-audit --no-fund --loglevel=error --engine-strict=false
