#!/usr/bin/env bash
# Builds the page template of `mocapz view`:
#   build.sh SRC_DIR OUT_DIR  →  OUT_DIR/viewer.bundle.js (IIFE, three.js inlined) and OUT_DIR/page.html
# Packages are installed from package-lock.json into OUT_DIR/node_modules, never into SRC_DIR.
set -euo pipefail

die() { echo "build.sh: error: $*" >&2; exit 1; }

[ $# -eq 2 ] || die "usage: build.sh SRC_DIR OUT_DIR"
[ -f "$1/viewer.js" ] || die "$1/viewer.js not found (SRC_DIR must be src/viewer)"
command -v node >/dev/null || die "node not found on PATH"
command -v npm >/dev/null || die "npm not found on PATH"
src=$(cd "$1" && pwd)
mkdir -p "$2" || die "cannot create $2"
out=$(cd "$2" && pwd)
[ "$out" != "$src" ] || die "OUT_DIR must differ from SRC_DIR"

cp "$src/package.json" "$src/package-lock.json" "$out/" || die "cannot copy package files to $out"
# No install scripts needed: esbuild's launcher finds its platform package by itself.
(cd "$out" && npm ci --no-audit --no-fund --ignore-scripts --loglevel=error) \
  || die "npm ci failed in $out (is the npm registry reachable?)"

# NODE_PATH: `three` resolves from OUT_DIR/node_modules although the sources live elsewhere.
NODE_PATH="$out/node_modules" "$out/node_modules/.bin/esbuild" "$src/viewer.js" \
  --bundle --format=iife --minify --target=es2020 --legal-comments=none --charset=ascii \
  --log-level=warning --outfile="$out/viewer.bundle.tmp.js" || die "esbuild failed"

# The bundle is inlined in a <script> element: no "</script" may end it ("<\/" reads the same
# inside JS strings and regexes), no "<!--" may change how it is parsed, no placeholder be in it.
node - "$out/viewer.bundle.tmp.js" "$out/viewer.bundle.js" <<'EOF' || die "post-processing the bundle failed"
const fs = require('fs');
const [from, to] = process.argv.slice(2);
const js = fs.readFileSync(from, 'utf8').replace(/<\/(script)/gi, '<\\/$1');
for (const bad of ['@MOCAPZ_DATA@', '@MOCAPZ_BUNDLE@'])
  if (js.includes(bad)) throw new Error(`the bundle contains ${bad}`);
if (/<\/script|<!--/i.test(js)) throw new Error('the bundle still contains </script or <!--');
fs.writeFileSync(to, js);
fs.unlinkSync(from);
EOF

# The template: exactly one of each placeholder, and only its own two closing script tags.
for p in @MOCAPZ_DATA@ @MOCAPZ_BUNDLE@; do
  [ "$(grep -o "$p" "$src/page.html" | wc -l)" -eq 1 ] || die "page.html must hold $p exactly once"
done
[ "$(grep -oi '</script' "$src/page.html" | wc -l)" -eq 2 ] || die "page.html must close exactly two <script> elements"
cp "$src/page.html" "$out/page.html" || die "cannot write $out/page.html"
echo "build.sh: $out/viewer.bundle.js ($(wc -c <"$out/viewer.bundle.js") bytes), $out/page.html"
