#!/usr/bin/env bash
# run_mpi.sh MPIEXEC PVBATCH SCRIPT ARGS...: SCRIPT under `MPIEXEC -n 2
# PVBATCH`.  Skips (status 77) with the reason when this machine cannot
# start two MPI processes at all (no shared memory in a container, a
# launcher that needs a host file, ...), so that a machine without working
# MPI tells apart "MPI does not run here" from a failure of the plugin.
set -u
mpiexec="$1"; pvbatch="$2"; shift 2
if ! probe="$(timeout 60 "$mpiexec" -n 2 /bin/sh -c 'echo ok' 2>&1)" || [ "$(printf '%s\n' "$probe" | grep -c '^ok$')" -ne 2 ]; then
  echo "run_mpi: '$mpiexec -n 2' cannot start two processes here; skipped:"
  printf '%s\n' "$probe" | head -20
  exit 77
fi
exec timeout 280 "$mpiexec" -n 2 "$pvbatch" "$@"
