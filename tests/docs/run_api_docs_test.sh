#!/usr/bin/env bash
# ctest driver of the API reference test (label `docs`): runs scripts/build-api-docs into OUT_DIR,
# which fails listing every doxygen warning on the public headers; skipped when doxygen is missing.
# Usage: run_api_docs_test.sh SOURCE_DIR OUT_DIR
set -euo pipefail
src="$1" out="$2"
if ! command -v doxygen >/dev/null 2>&1; then
  echo "GEOTRACK-SKIPPED: doxygen missing (scripts/install-deps installs it)"
  exit 0
fi
rm -rf "$out"
exec "$src/scripts/build-api-docs" "$out"
