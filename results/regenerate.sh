#!/usr/bin/env bash
# Regenerates the committed rows of results/experiments/ and results/specialisation/ from the
# checked-out commit: each summary JSON records the commit, the command, the seeds, fit,
# source and runs.
#
#   results/regenerate.sh [STEP ...]
#
# Steps, in this order by default (data table spec spec-vr):
#   data              the robot kitchens and the VR batches, into $KB_REGEN/kb-exp and kb-spec
#   table             every table-setting row of `kb experiment list` (100 runs each), then the report
#   spec              the specialisation experiment: 500 heuristic training runs, kb learn, the
#                     fitted and unfitted general plans against the specialised one
#   spec-vr           the specialisation models trained on the table-setting rows' robot episodes
#                     (needs `table` with LOG=1 first, over the same memory)
#   shape-grasps      optional, not in the default: the shape-grasp experiment (results/shape_grasps)
#   predictive-grasp  optional, not in the default: the humanoid's predictive grasps (results/predictive_grasp)
#
# Environment: KB_REGEN (default ./kb-regen) holds the memories and generated logs; JOBS (default 2)
# worker processes; ROWS (default: all) the table-setting rows to run, space-separated; LOG=1 records
# every table-setting run as a robot episode in the memory (what `spec-vr` trains on; about halves
# the runs' speed on a loaded machine, so off by default: the rows are the same either way).
# Run it on a clean tree: the summaries record `<commit>+dirty` otherwise.
set -euo pipefail

cd "$(dirname "$0")/.."
REGEN=${KB_REGEN:-kb-regen}
JOBS=${JOBS:-2}
export PYTHONPATH=$PWD
KB=(nice -n 10 .venv/bin/kb)
STEPS=("$@")
[ ${#STEPS[@]} -eq 0 ] && STEPS=(data table spec spec-vr)

for step in "${STEPS[@]}"; do
  case "$step" in
    data)
      "${KB[@]}" --data-dir "$REGEN/kb-exp" demo-data kitchens --out "$REGEN/demo-logs/kitchens" --ingest
      "${KB[@]}" --data-dir "$REGEN/kb-exp" demo-data generate LikeReal 3Var 3VarThird LeftSide \
        --out "$REGEN/demo-logs" --ingest
      "${KB[@]}" --data-dir "$REGEN/kb-spec" demo-data kitchens --out "$REGEN/demo-logs/kitchens-spec" --ingest
      ;;
    table)
      LOGGING=(--no-log)
      [ "${LOG:-0}" = 1 ] && LOGGING=()
      if [ -n "${ROWS:-}" ]; then
        # shellcheck disable=SC2086  # ROWS is a list of names
        "${KB[@]}" --data-dir "$REGEN/kb-exp" experiment run $ROWS --runs 100 --jobs "$JOBS" "${LOGGING[@]}" \
          --out results/experiments
      else
        "${KB[@]}" --data-dir "$REGEN/kb-exp" experiment run --all --runs 100 --jobs "$JOBS" "${LOGGING[@]}" \
          --out results/experiments
      fi
      "${KB[@]}" --data-dir "$REGEN/kb-exp" experiment report --out results/experiments
      ;;
    spec)
      "${KB[@]}" --data-dir "$REGEN/kb-spec" experiment run specialisation --runs 500 --eval-runs 25 \
        --jobs "$JOBS" --out results/specialisation
      ;;
    spec-vr)
      "${KB[@]}" --data-dir "$REGEN/kb-exp" experiment run specialisation --variant vr --skip-training \
        --eval-runs 25 --jobs "$JOBS" --out results/specialisation
      ;;
    shape-grasps)
      KB_DATA_DIR="$REGEN/kb-grasp" "${KB[@]}" experiment run ShapeGrasps --jobs "$JOBS" --seed 0 --eval-runs 2
      ;;
    predictive-grasp)
      "${KB[@]}" --data-dir "$REGEN/teleop/kb" experiment run PredictiveGrasp --demos "$REGEN/teleop/demos" \
        --jobs 3 --retrain
      ;;
    *)
      echo "regenerate.sh: expected a step among data table spec spec-vr shape-grasps predictive-grasp, got $step" >&2
      exit 2
      ;;
  esac
done
