#!/usr/bin/env bash
# The array-job path end to end on a single-node Slurm (deploy/slurm/single-node.sh): plan a
# 4-point sweep (the analytic margin scenario at 0..3 ticks of actuation delay, all passing), submit it as an array job, wait, collect, and check that every
# point passed. Also checks deploy/k8s/sweep-job.yaml for YAML syntax and shape. Run as root
# from the repository root after `cargo build --release --workspace`. Exit 0 when all holds.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=$(pwd)/target/release
[[ -x "$bin/esail-bench" ]] || { echo "build first: cargo build --release --workspace" >&2; exit 2; }
deploy/slurm/single-node.sh >/dev/null

dir=$(mktemp -d /tmp/esail-slurm-sweep.XXXXXX)
"$bin/esail-bench" sweep configs/scenarios/margin-spin-rate-reduced.toml \
    --set actuation-delay-ticks=0,1,2,3 --out "$dir" --plan-only
n=$(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))['points']))" "$dir/sweep-plan.json")
cd "$dir"
# --wait: until every task ends; its status is the worst task's (the check below says more).
sbatch --wait --array=0-$((n - 1)) \
    --export=ALL,SWEEP_DIR="$dir",ESAIL_BENCH="$bin/esail-bench",ESAIL_BIN_DIR="$bin" \
    "$OLDPWD/deploy/slurm/sweep.sbatch" || echo "sbatch: a task failed"
cd "$OLDPWD"
for log in "$dir"/esail-sweep-*.log; do echo "$(basename "$log"): $(tail -n 1 "$log")"; done
"$bin/esail-bench" sweep --collect "$dir"
python3 - "$dir/sweep.json" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))
s = t["summary"]
assert s["points"] == 4 and s["pass"] == 4, s
print("slurm array sweep: 4 of 4 points passed, collected")
PY

python3 - deploy/k8s/sweep-job.yaml <<'PY'
import sys
try:
    import yaml
except ImportError:
    sys.exit("python3 yaml is missing: python3 -m pip install pyyaml")
job = yaml.safe_load(open(sys.argv[1]))
assert job["kind"] == "Job" and job["apiVersion"] == "batch/v1", job
spec = job["spec"]
assert spec["completionMode"] == "Indexed" and spec["completions"] >= 1
c = spec["template"]["spec"]["containers"][0]
assert c["command"][:3] == ["esail-bench", "sweep", "/data/sweep"] and c["command"][-1] == "--point"
assert spec["template"]["spec"]["restartPolicy"] == "Never"
print("deploy/k8s/sweep-job.yaml: valid YAML, an Indexed Job running one point per index")
PY
rm -rf "$dir"
