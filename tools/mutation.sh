#!/usr/bin/env bash
# Mutation score of the modules that decide what the project reports, each against its fast tests.
#   tools/mutation.sh                 every module below
#   tools/mutation.sh reproduction/claims.py   one module (its tests from the table)
# Each module is mutated in a fresh copy of the tree (mutmut, the dev extra), so the work tree is
# never touched (a test list may carry pytest options: calibration/fit.py deselects the 40 s
# bootstrap test, which checks targets.py's resampling; the fit's round trips stay); prints one
# line per module: killed / (mutants with tests) and the score.  With
# MUTATION_OUT=DIR the surviving mutants of each module (their diffs) are kept in DIR/<module>.txt,
# with the 'suspicious' ones (a worker that ended outside the tests: the one run by hand passed).
# With MUTATION_SAMPLE=N only N mutants drawn at random (seed 0) from the module's are run, for a
# module whose every mutant would take hours: the score is then given with its binomial error.
set -euo pipefail
cd "$(dirname "$0")/.."
declare -A TESTS=(
  [reproduction/claims.py]="tests/test_claims.py"
  [reproduction/seeds.py]="tests/test_claims.py tests/test_analysis_measure.py"
  [reduced2d/window.py]="tests/test_window.py tests/test_analysis_measure.py"
  [reduced2d/analysis/gathering.py]="tests/test_analysis_gathering.py"
  [reduced2d/analysis/density.py]="tests/test_analysis_density.py tests/test_analysis_measure.py"
  [reduced2d/analysis/fluctuations.py]="tests/test_analysis_fluctuations.py"
  [reduced2d/analysis/order.py]="tests/test_analysis_order.py"
  [reduced2d/analysis/velocity.py]="tests/test_analysis_velocity.py tests/test_analysis_measure.py"
  [reduced2d/analysis/correlation.py]="tests/test_analysis_correlation.py"
  [reduced2d/analysis/alignment.py]="tests/test_analysis_alignment.py"
  [reduced2d/analysis/measure.py]="tests/test_analysis_measure.py"
  [reduced2d/analysis/_validation.py]="tests/test_analysis_checks.py tests/test_analysis_gathering.py tests/test_analysis_density.py tests/test_analysis_fluctuations.py tests/test_analysis_order.py tests/test_analysis_velocity.py tests/test_analysis_correlation.py tests/test_analysis_alignment.py"
  [calibration/fit.py]="tests/test_calibration_fit_parts.py tests/test_calibration_synthetic.py --deselect=tests/test_calibration_synthetic.py::test_bootstrap_errors_equal_the_spread_of_fits_over_independent_data"
  [calibration/targets.py]="tests/test_calibration_targets.py tests/test_calibration_synthetic.py"
  [bouncing3d/stats.py]="tests/test_bouncing3d_stats.py"
  [bouncing3d/observers.py]="tests/test_bouncing3d_observers.py tests/test_bouncing3d_engine.py tests/test_bouncing3d_impacts.py"
  [bouncing3d/actuators.py]="tests/test_bouncing3d_engine.py tests/test_bouncing3d_roughness.py tests/test_bouncing3d_isotropy.py"
  [rods_common/wall.py]="tests/test_twin_measures.py tests/test_wall.py"
  [rods_common/collision.py]="tests/test_twin_measures.py tests/test_collide.py"
)
modules=("$@")
[ ${#modules[@]} -eq 0 ] && modules=("${!TESTS[@]}")
for module in "${modules[@]}"; do
  tests=${TESTS[$module]:?"no tests listed for $module in tools/mutation.sh"}
  work=$(mktemp -d)
  git archive HEAD | tar -x -C "$work"
  {
    echo; echo "[tool.mutmut]"
    echo "source_paths = [\"$module\"]"
    printf 'pytest_add_cli_args_test_selection = [%s]\n' "$(printf '"%s",' $tests | sed 's/,$//')"
    echo 'also_copy = ["reduced2d", "bouncing3d", "calibration", "rods_common", "reproduction", "tests"]'
  } >> "$work/pyproject.toml"
  if [ -n "${MUTATION_SAMPLE:-}" ]; then
    (cd "$work" && { mutmut run "no.such.mutant" > mutmut.log 2>&1 || true
      names=$(python - "$module" "$MUTATION_SAMPLE" <<'PY'
import json, random, sys
keys = sorted(json.load(open(f"mutants/{sys.argv[1]}.meta"))["exit_code_by_key"])
print(" ".join(random.Random(0).sample(keys, min(int(sys.argv[2]), len(keys)))))
PY
)
      echo "$names" | tr ' ' '\n' > sample.txt
      mutmut run $names >> mutmut.log 2>&1 || true
      mutmut results --all true > results.txt 2>/dev/null || true; })
    python - "$work" "$module" <<'PY'
import math, sys
work, module = sys.argv[1:]
sample = set(open(f"{work}/sample.txt").read().split())
status = {}
for line in open(f"{work}/results.txt"):
    name, _, state = line.strip().partition(": ")
    if name in sample:
        status[name] = state
count = {s: list(status.values()).count(s) for s in set(status.values())}
tested = len(sample) - count.get("no tests", 0) - count.get("skipped", 0)
p = count.get("killed", 0) / max(tested, 1)
print(f"{module}: {count.get('killed', 0)} / {tested} killed = {100 * p:.1f} +- "
      f"{100 * math.sqrt(p * (1 - p) / max(tested, 1)):.1f} % in a random sample of {len(sample)} mutants ({count})")
PY
  else
  (cd "$work" && mutmut run > mutmut.log 2>&1 && mutmut export-cicd-stats > /dev/null 2>&1) || true
  python - "$work/mutants/mutmut-cicd-stats.json" "$module" <<'PY'
import json, sys
try:
    s = json.load(open(sys.argv[1]))
except OSError:
    print(f"{sys.argv[2]}: mutmut did not finish (see its mutmut.log)"); raise SystemExit
tested = s["total"] - s["no_tests"] - s["skipped"]
print(f"{sys.argv[2]}: {s['killed']} / {tested} killed = {100 * s['killed'] / max(tested, 1):.1f} %"
      f" (survived {s['survived']}, timeout {s['timeout']}, suspicious {s['suspicious']}"
      f" (the worker ended outside the tests), segfault {s['segfault']}, no tests {s['no_tests']})")
PY
  fi
  if [ -n "${MUTATION_OUT:-}" ]; then
    mkdir -p "$MUTATION_OUT"
    (cd "$work" && for m in $(mutmut results 2>/dev/null | awk -F: '/: (survived|suspicious)/ {print $1}'); do
       echo "== $m"; mutmut show "$m" 2>/dev/null; done) > "$MUTATION_OUT/${module//\//_}.txt" || true
  fi
  rm -rf "$work"
done
