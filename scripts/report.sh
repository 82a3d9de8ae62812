#!/usr/bin/env bash
# Render results/REPORT.md from every benchmark run that exists (main job, ablations, fault matrix).
set -euo pipefail
cd "$(dirname "$0")/.."
MAIN=${MAIN:-outputs/reproduce}
REPORT=${REPORT:-results}
ARGS=(--main "$MAIN/bench_paper40" --output "$REPORT")
[ -d "$MAIN/bench_unseen" ] && ARGS+=(--unseen "$MAIN/bench_unseen")
[ -f outputs/ablations/bench/episodes.jsonl ] && ARGS+=(--ablations outputs/ablations/bench)
[ -f outputs/ablations/bench_ingredients/episodes.jsonl ] && ARGS+=(--extra \
  "Ours+ ingredients and demonstration counts (3 seeds, the paper's 40 scenarios)=outputs/ablations/bench_ingredients")
[ -f outputs/faults/bench/episodes.jsonl ] && ARGS+=(--faults outputs/faults/bench)
cat "$MAIN/timings.txt" outputs/ablations/timings.txt outputs/faults/timings.txt 2>/dev/null > "$MAIN/all_timings.txt" || true
ARGS+=(--timings "$MAIN/all_timings.txt")
[ -f results/NOTES.md ] && [ "$REPORT" = results ] && ARGS+=(--notes results/NOTES.md)
.venv/bin/adaptive-wiping-bench report "${ARGS[@]}"
# the figures model cards quote travel with the package (tests/test_policy.py checks they match summary.json)
[ "$REPORT" = results ] && cp results/headline.json lerobot_adaptive_wiping/reported_results.json
# one traced episode of every method: the README's force-tracking figure
.venv/bin/adaptive-wiping-bench plot --run "$MAIN/bench_paper40" --scenario s2f1/low \
  --output "$REPORT/figures/episode_s2f1_low.png" || echo "no traced s2f1/low episode in $MAIN/bench_paper40"
