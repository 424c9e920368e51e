#!/usr/bin/env bash
# The client check: generates a Python client (openapi-python-client) and a
# TypeScript one (openapi-typescript + openapi-fetch) from the committed
# openapi/openapi.json, type-checks a program against each (mypy --strict,
# tsc --strict) and runs both against the satrack serving at BASE_URL. The
# generated code is not kept: the Python client goes to a temporary directory,
# the TypeScript types to the ignored typescript/generated/.
#
# Usage: tests/clients/run.sh BASE_URL (e.g. http://127.0.0.1:18556)
set -euo pipefail
base_url=${1:?usage: tests/clients/run.sh BASE_URL}
here=$(cd "$(dirname "$0")" && pwd)
document="$here/../../openapi/openapi.json"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "--- python: openapi-python-client, mypy --strict"
python3 -m venv "$work/venv"
"$work/venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$here/python/requirements.txt"
"$work/venv/bin/openapi-python-client" generate --path "$document" --config "$here/python/config.yaml" \
    --meta none --output-path "$work/python/satrack_client"
cp "$here/python/check.py" "$work/python/"
# mypy follows the imports into the generated package, which must pass --strict too.
(cd "$work/python" && "$work/venv/bin/mypy" --strict --no-incremental check.py)
(cd "$work/python" && "$work/venv/bin/python" check.py "$base_url")

echo "--- typescript: openapi-typescript, openapi-fetch, tsc --strict"
cd "$here/typescript"
npm ci --no-audit --no-fund --silent
# Defaults are not required in request bodies (they are what the server
# assumes when a field is absent).
npx --no-install openapi-typescript "$document" --output generated/satrack.ts --default-non-nullable false
npx --no-install tsc --project tsconfig.json
node out/check.js "$base_url"
