#!/usr/bin/env bash
# Trains the behavior policies of the three locomotion tasks in the background,
# one thread each, logs in runs/behavior-TASK/log.txt. Re-running resumes from
# each run's last checkpoint. Stop with: pkill -f "boms behavior train"
set -euo pipefail
cd "$(dirname "$0")/.."
for task in ${TASKS:-hopper halfcheetah walker2d}; do
  mkdir -p runs/behavior-$task
  nohup nice -n 19 ./build/bin/boms --seed 0 --threads 1 behavior train $task \
    --config configs/behavior.toml --out runs/behavior-$task >> runs/behavior-$task/log.txt 2>&1 &
done
