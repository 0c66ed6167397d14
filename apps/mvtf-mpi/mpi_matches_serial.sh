#!/bin/sh
# CTest: a 2-rank mvtf-mpi build (with a derived attribute and per-brick GMMs) must be
# byte-identical (store checksum) to the serial `mvtf store build` of the same input.
# Usage: mpi_matches_serial.sh MVTF MVTF_MPI MPIEXEC
set -eu
MVTF=$1
MVTF_MPI=$2
MPIEXEC=${3:-mpirun}
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
"$MVTF" synth seismic --out "$DIR/in" --size 60,44,52 --quiet
"$MVTF" store build "$DIR/in/manifest.json" --out "$DIR/serial.zarr" --chunk 16 --derive amplitude --quiet
"$MPIEXEC" --allow-run-as-root --oversubscribe -np 2 "$MVTF_MPI" "$DIR/in/manifest.json" --out "$DIR/mpi.zarr" \
  --chunk 16 --derive amplitude --threads 1
A=$("$MVTF" store info "$DIR/serial.zarr" --checksum)
B=$("$MVTF" store info "$DIR/mpi.zarr" --checksum)
echo "serial $A  mpi $B"
[ "$A" = "$B" ]
