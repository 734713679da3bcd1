#!/usr/bin/env bash
# The bad inputs and faults of issue 27 against a built `kolsky`, as a user would meet them.
# Prints one line per case (exit status, crash, data lost) and the totals for docs/validation.md.
#   scripts/fault-probe.sh [KOLSKY]      (default build/bin/kolsky; needs root for the tmpfs cases)
set -uo pipefail
cd "$(dirname "$0")/.."
K=$(realpath "${1:-build/bin/kolsky}")
S=$(realpath data/scenarios/study/specimen-I-100MPa.toml)
B=$(realpath data/scenarios/study/granite-disc.toml)
W=$(mktemp -d)
trap 'umount "$W/full" "$W/ro" 2>/dev/null; rm -rf "$W"' EXIT
tiny="--element-size-mm 3 --end-time-us 20"
cases=0 crashes=0 lost=0 accepted=0
report() {  # name status lost(0/1) expect_refusal(0/1)
  local name=$1 status=$2 data_lost=$3 refuse=$4 note=""
  cases=$((cases + 1))
  if ((status >= 128 && status != 124)); then crashes=$((crashes + 1)); note="CRASH (signal $((status - 128)))"; fi
  if ((data_lost)); then lost=$((lost + 1)); note="$note DATA LOST"; fi
  if ((refuse && (status == 0 || status == 124))); then accepted=$((accepted + 1)); note="$note accepted"; fi
  printf '%-44s exit %3d %s\n' "$name" "$status" "$note"
}
scenario() { printf 'base = "%s"\nname = "probe"\n%s\n' "$B" "$1" >"$W/s.toml"; echo "$W/s.toml"; }
run() { timeout 20 "$K" "$@" >"$W/log" 2>&1; echo $?; }

for bad in "[material]
youngs_modulus_GPa = 1e308" "[material]
youngs_modulus_GPa = 1e-12" "[material]
density_kg_m3 = 1e300" "[loading]
peak_MPa = 1e6" "[mesh]
max_element_size_mm = 1e-9" "[mesh]
max_element_size_mm = 0.05" "[[specimen.slot]]
name = \"s\"
centre_mm = [0, 0]
length_mm = 10
width_mm = 0.0001
angle_deg = 0"; do
  f=$(scenario "$bad")
  label=${bad//$'\n'/ }
  report "check: ${label:0:36}" "$(run scenario check "$f")" 0 1
done
printf 'base = "/dev/zero"\nname = "x"\n' >"$W/z.toml"
report "check: base = /dev/zero" "$(run scenario check "$W/z.toml")" 0 1
mkdir -p "$W/dir.toml"
report "check: a folder as scenario" "$(run scenario check "$W/dir.toml")" 0 1
for flag in "--end-time-us nan" "--element-size-mm nan" "--time-step-ns 0"; do
  # shellcheck disable=SC2086
  report "simulate $flag" "$(run simulate "$S" $flag --out "$W/f.h5")" 0 1
done
cp "$S" "$W/scene.toml"
sed -i "s|^base = \"specimen-I.toml\"|base = \"$(dirname "$S")/specimen-I.toml\"|" "$W/scene.toml"
before=$(md5sum <"$W/scene.toml")
# shellcheck disable=SC2086
st=$(run simulate "$W/scene.toml" $tiny --out "$W/o.h5" --gauges-csv "$W/scene.toml")
report "simulate --gauges-csv naming the scenario" "$st" "$([[ $(md5sum <"$W/scene.toml") == "$before" ]] && echo 0 || echo 1)" 1
printf 'time_s,a,b\n0,0,0\n1e-7,0,0\n' >"$W/g.csv"
before=$(md5sum <"$W/g.csv")
st=$(run pulses --gauges "$W/g.csv" --out "$W/p.h5" --csv "$W/g.csv")
report "pulses --csv naming the gauge file" "$st" "$([[ $(md5sum <"$W/g.csv") == "$before" ]] && echo 0 || echo 1)" 1
st=$(run simulate "$S" $tiny --out "$W/missing/c.h5")
report "simulate --out in a missing folder" "$st" 0 1
if mkdir -p "$W/full" && mount -t tmpfs -o size=2m tmpfs "$W/full" 2>/dev/null; then
  # shellcheck disable=SC2086
  run simulate "$S" --element-size-mm 6 --end-time-us 5 --out "$W/full/c.h5" >/dev/null
  before=$(md5sum <"$W/full/c.h5")
  # shellcheck disable=SC2086
  st=$(run simulate "$S" $tiny --out "$W/full/c.h5")
  report "simulate onto a full 2 MB tmpfs" "$st" "$([[ $(md5sum <"$W/full/c.h5") == "$before" ]] && echo 0 || echo 1)" 1
  printf 'x\n' >"$W/full/g.csv"
  dd if=/dev/zero of="$W/full/filler" bs=4k >/dev/null 2>&1  # the disk is now full
  st=$(run simulate "$S" $tiny --out "$W/o2.h5" --gauges-csv "$W/full/g.csv")
  report "simulate --gauges-csv onto the full tmpfs" "$st" "$([[ $(cat "$W/full/g.csv") == x ]] && echo 0 || echo 1)" 1
  mkdir -p "$W/ro" && mount -t tmpfs -o size=1m,ro tmpfs "$W/ro"
  st=$(run simulate "$S" $tiny --out "$W/ro/c.h5")
  report "simulate --out in a read-only folder" "$st" 0 1
fi
# Kills at random points of simulate over an earlier result: /setup and /simulation must agree.
# shellcheck disable=SC2086
"$K" simulate "$S" $tiny --out "$W/k.h5" >/dev/null 2>&1
for delay in 0.15 0.25 0.3 0.35 0.4 0.45; do
  "$K" simulate "$S" --element-size-mm 3 --end-time-us 25 --out "$W/k.h5" >/dev/null 2>&1 &
  sleep "$delay"
  kill -9 $! 2>/dev/null
  wait $! 2>/dev/null
  sleep 0.05
  sim=$(h5dump -a /simulation/end_time_s "$W/k.h5" 2>/dev/null | grep -oE '[0-9.e-]+' | tail -1)
  set_end=$(h5dump -d /setup/scenario_toml "$W/k.h5" 2>/dev/null | grep -oE 'end_time_us = [0-9]+' | grep -oE '[0-9]+$')
  sim_us=$(awk -v s="$sim" 'BEGIN { printf "%d", s * 1e6 + 0.5 }')
  mixed=$([[ -n $sim && -n $set_end && $sim_us == "$set_end" ]] && echo 0 || echo 1)
  report "SIGKILL of simulate after ${delay} s" 0 "$mixed" 0
done
echo "cases $cases, crashes $crashes, data lost $lost, bad inputs accepted $accepted ($K)"
