#!/usr/bin/env bash
# Browser end-to-end test of the web demo: installs Chromium and playwright-core when missing,
# builds the wasm page, serves www/ on a free loopback port and runs tests/browser/test.mjs.
set -euo pipefail
cd "$(dirname "$0")/../.."

# Debian's Chromium (Playwright's own browser download cannot work on this network).
if [ ! -x /usr/bin/chromium ]; then
  apt-get update
  apt-get install -y chromium chromium-driver
fi

# playwright-core only (it ships no browser); never `npx playwright install`.
if [ ! -d tests/browser/node_modules/playwright-core ]; then
  npm install --prefix tests/browser --no-audit --no-fund
fi

# Builds the wasm into www/pkg and the bed assets (www/bed-calibrated.csv, the default
# preset's, and www/bed.csv, the reduced one's).
bash web/build.sh

# The study's comparison 1 (OC 1 and 2, the page's default calibrated preset, seed 1)
# from `tetherdem paper`, on the same bed as the page's: the page's end-of-study
# metrics must equal it.
paper_out=target/browser-paper
cargo run --release -q -p tetherdem-cli -- paper --scale calibrated --oc 1,2 --checkpoint-every 0 --record \
  --cache "$paper_out/bed-cache" --out "$paper_out" > "$paper_out.log" 2>&1 \
  || { cat "$paper_out.log"; exit 1; }
if ! cmp -s "$(ls "$paper_out"/bed-cache/bed_calibrated_seed1_*.csv | grep -v contacts | head -1)" www/bed-calibrated.csv; then
  echo "the paper run's bed differs from www/bed-calibrated.csv" >&2
  exit 1
fi
export TETHERDEM_PAPER_JSON="$paper_out/comparison.json"
# Its recording, for the page's study replay, served as www/replay-test/.
ln -sfn "$(pwd)/$paper_out" www/replay-test

# A free loopback port: bind port 0 and let the kernel choose.
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()')
url="http://127.0.0.1:${port}/"

server_log=$(mktemp)
server_pid=""
cleanup() {
  if [ -n "$server_pid" ]; then
    kill "$server_pid" 2>/dev/null || true
    wait "$server_pid" 2>/dev/null || true
  fi
  rm -f "$server_log" www/replay-test
}
trap cleanup EXIT

python3 -m http.server "$port" --bind 127.0.0.1 --directory www >"$server_log" 2>&1 &
server_pid=$!

# Wait (at most ~10 s) until the server answers.
up=0
for _ in $(seq 1 50); do
  if curl -fsS -o /dev/null --max-time 1 "$url" 2>/dev/null; then
    up=1
    break
  fi
  if ! kill -0 "$server_pid" 2>/dev/null; then
    break
  fi
  sleep 0.2
done
if [ "$up" -ne 1 ]; then
  echo "http server on ${url} did not answer; its log:" >&2
  cat "$server_log" >&2
  echo "browser: 0 passed, 1 failed"
  exit 1
fi

status=0
node tests/browser/test.mjs "$url" || status=$?
exit "$status"
