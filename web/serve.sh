#!/usr/bin/env bash
# Builds the browser demo and serves www/ on 127.0.0.1 (PORT, default 8000).
set -euo pipefail
cd "$(dirname "$0")/.."
bash web/build.sh
port=${PORT:-8000}
echo "tetherdem demo: http://127.0.0.1:${port}/  (Ctrl-C to stop)"
exec python3 -m http.server "$port" --bind 127.0.0.1 --directory www
