#!/bin/sh
# Large-volume scale run (§6.3, issue 10): generate a six-attribute seismic survey on disk
# (default 1152 x 1152 x 1024 x 6 float32 = 32.6 GB), build the store with a 4 GB memory
# budget, then measure the out-of-core frames at 800x800 with a 4 GB brick cache, the
# per-brick GMM query (with its missed-voxel fraction) and the build throughput. The data
# is deleted at the end. Results: JSON lines in $DIR/results.jsonl (and on stdout).
#
# usage: bench/scale_run.sh [NX NY NZ]   (env: MVTF=path/to/mvtf, MVTF_SCALE_DIR=work dir,
#                                          TILE="288 288 256", KEEP=1 keeps the data)
set -eu
HERE=$(cd "$(dirname "$0")" && pwd)
MVTF=${MVTF:-$HERE/../build/bin/mvtf}
DIR=${MVTF_SCALE_DIR:-/tmp/mvtf_scale}
NX=${1:-1152}; NY=${2:-1152}; NZ=${3:-1024}
set -- ${TILE:-288 288 256}
TX=$1; TY=$2; TZ=$3
BYTES=$((NX * NY * NZ * 4 * 6))
# Source + store (about the source's size: float noise barely compresses) + slack.
NEED_KB=$((BYTES / 1024 * 21 / 10))
mkdir -p "$DIR"
FREE_KB=$(df -Pk "$DIR" | awk 'NR == 2 { print $4 }')
if [ "$FREE_KB" -lt "$NEED_KB" ]; then
  echo "scale_run: needs $((NEED_KB / 1048576)) GiB free in $DIR, has $((FREE_KB / 1048576)) GiB" >&2
  exit 1
fi
cleanup() { [ "${KEEP:-0}" = 1 ] || rm -rf "$DIR/survey" "$DIR/S.zarr" "$DIR/S.zarr.scratch"; }
trap cleanup EXIT
OUT=$DIR/results.jsonl
: > "$OUT"
log() { echo "$1" | tee -a "$OUT"; }
log "{\"machine\": \"$(nproc) cores, $(free -g | awk '/Mem/ {print $2}') GiB, $(uname -r)\", \"dims\": [$NX, $NY, $NZ], \"attributes\": 6, \"bytes\": $BYTES}"
log "$(/usr/bin/python3 "$HERE/scale_gen.py" "$MVTF" "$DIR/survey" "$NX" "$NY" "$NZ" "$TX" "$TY" "$TZ")"
sync
log "$("$MVTF" store build "$DIR/survey/manifest.json" --out "$DIR/S.zarr" --memory 4G --json --quiet | tr -d '\n ')"
log "{\"store_bytes\": $(du -sb "$DIR/S.zarr" | cut -f1)}"
cat > "$DIR/amp_tf.json" <<'TF'
{"mvtf_tf": 1, "kind": "1d", "name": "strong amplitude", "bins": 256,
 "group": {"id": 1, "name": "strong", "color": [1, 0.8, 0.4]},
 "tf": {"attribute": {"name": "amplitude"},
        "points": [{"value": -2, "color": [0.2, 0.4, 1], "opacity": 0.6}, {"value": -0.6, "color": [0.2, 0.4, 1], "opacity": 0},
                   {"value": 0.6, "color": [1, 0.6, 0.2], "opacity": 0}, {"value": 2.4, "color": [1, 0.6, 0.2], "opacity": 0.6}],
        "widgets": []}}
TF
# Drop the page cache where allowed, so the frames read bricks from disk.
sync; (echo 3 > /proc/sys/vm/drop_caches) 2>/dev/null || true
log "$("$MVTF" render "$DIR/S.zarr" --tf "$DIR/amp_tf.json" --cache 4G --size 800 --step 1 --shading none --quiet --out "$DIR/frame.png" --timings - | tr -d '\n ')"
POLY="amplitude:1,0.8 2.5,0.8 2.5,2.6 1,2.6"
log "$("$MVTF" store query "$DIR/S.zarr" --polygon "$POLY" --json --quiet | tr -d '\n ')"
log "$("$MVTF" store query "$DIR/S.zarr" --polygon "$POLY" --polygon "semblance:0.6,0.2 1,0.2 1,1 0.6,1" --missed --json --quiet | tr -d '\n ')"
