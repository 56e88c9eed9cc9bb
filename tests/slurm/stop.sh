#!/usr/bin/env bash
# Stops the daemons tests/slurm/start.sh DIR started, by the pids it wrote to DIR/pids/:
# SIGTERM, then SIGKILL after 10 s. Only those processes, never any other by name.
set -uo pipefail
dir=${1:?usage: stop.sh DIR}
for name in slurmd slurmctld munged; do
    file=$dir/pids/$name.pid
    [ -s "$file" ] || continue
    pid=$(cat "$file")
    # The pid must still be that daemon (not a reused pid of another program).
    if [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$name" ]; then
        kill -TERM "$pid" 2>/dev/null
        for _ in $(seq 100); do
            [ -d "/proc/$pid" ] || break
            sleep 0.1
        done
        if [ -d "/proc/$pid" ]; then
            echo "tests/slurm/stop.sh: $name ($pid) ignored SIGTERM: killing it" >&2
            kill -KILL "$pid" 2>/dev/null
        fi
    fi
    rm -f "$file"
done
