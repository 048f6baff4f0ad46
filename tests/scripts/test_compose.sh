#!/usr/bin/env bash
# compose/: `docker-compose config` (Debian's docker-compose, installed by scripts/setup)
# accepts compose/compose.yaml with a set of keys from scripts/keys, and the resolved file
# runs each process in its own container, the coupler binding tcp with CURVE, the services
# connecting to it, each with only its own keys as secrets, and the output on a volume. It
# also checks that the image is built from Debian 12 only. It does not build or run the
# containers: compose/run_local does (scripts/test --containers; README, Containers).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
command -v docker-compose >/dev/null || { echo "docker-compose is missing: run scripts/setup"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
/usr/bin/python3 "$here/scripts/keys" "$tmp/keys" >/dev/null
mkdir "$tmp/out"
config=$(CGC_KEYS="$tmp/keys" CGC_OUT="$tmp/out" CGC_SCENE=tiny.yaml \
  docker-compose -f "$here/compose/compose.yaml" config)
fail=0
expect() {  # expect TEXT WHY
  grep -qF -- "$1" <<<"$config" || { echo "FAIL: $2: '$1' not in the resolved compose file"; fail=1; }
}
expect "coupler /scenes/tiny.yaml --out /out/run --endpoint tcp://0.0.0.0:5555" "the coupler binds tcp"
expect "--keys /run/secrets" "CURVE keys from the secrets"
expect "dem_service --connect tcp://coupler:5555 --keys /run/secrets" "the dem connects with keys"
expect "fluid_service --connect tcp://coupler:5555 --keys /run/secrets" "the fluid connects with keys"
expect "device: $tmp/out" "the output volume"
for k in coupler.key coupler.pub dem.key dem.pub fluid.key fluid.pub; do
  expect "file: $tmp/keys/$k" "secret $k"
done
# Each container gets only its own secret key.
/usr/bin/python3 - "$config" <<'PY' || fail=1
import sys, yaml
c = yaml.safe_load(sys.argv[1])
want = {"coupler": {"coupler.key", "dem.pub", "fluid.pub"}, "dem": {"dem.key", "coupler.pub"},
        "fluid": {"fluid.key", "coupler.pub"}}
for name, keys in want.items():
    got = {s["target"] for s in c["services"][name]["secrets"]}
    if got != keys:
        print(f"FAIL: {name} gets the secrets {sorted(got)}, expected {sorted(keys)}")
        sys.exit(1)
PY
# The FROM lines name the build arguments BASE and SLIM, whose defaults are Debian 12 and
# Debian 12 slim (compose/run_local sets both to a Debian 12 image made from Debian's packages).
froms=$(grep -E '^FROM ' "$here/compose/Containerfile" | awk '{print $2}')
for f in $froms; do
  case "$f" in '${BASE}'|'${SLIM}') ;; *) echo "FAIL: the image starts from $f, not \${BASE} or \${SLIM}"; fail=1;; esac
done
grep -qx 'ARG BASE=debian:12' "$here/compose/Containerfile" || { echo "FAIL: BASE does not default to debian:12"; fail=1; }
grep -qx 'ARG SLIM=debian:12-slim' "$here/compose/Containerfile" || { echo "FAIL: SLIM does not default to debian:12-slim"; fail=1; }
[ $fail = 0 ] && echo "compose/compose.yaml: valid, three containers, CURVE keys as secrets, output volume"
exit $fail
