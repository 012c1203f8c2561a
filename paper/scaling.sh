#!/usr/bin/env bash
# Scaling study (issue 6): the trunk-and-cup and a beam (the fingers example's bar, 180 × 35 × 35 mm, held
# by three fingertips) at S times the paper's DoFs (`softinv run ROBOT --size S`) on each backend, and the
# time of each phase against DoFs. Each run steps the closed loop --steps times; the first --warm-up steps
# (allocations, contacts appearing) are left out and the median of each phase over the others is kept.
#
# Usage: paper/scaling.sh [--softinv PATH] [--out DIR] [--backends "cpu-ref cpu ..."] [--robots "trunk-cup fingers"]
#                         [--sizes "1 2 4 8 16"] [--max-size ROBOT:BACKEND:S ...] [--steps N] [--warm-up K]
#                         [--timeout SEC] [--keep] [--aggregate-only]
#        paper/scaling.sh SOFTINV OUT [STEPS]          (the older positional form)
#   --softinv   the softinv binary (default build/apps/softinv)
#   --out       the output folder (default paper/scaling); runs of several calls accumulate there
#   --backends  default: the backends `softinv backends` reports usable here (not auto)
#   --sizes     default "1 2 4 8 16", and 32 for the gpu-* backends
#   --max-size  leave out the sizes above S for that robot and backend (`*` matches any); repeatable
#   --steps     steps per run (default 6); --warm-up: steps left out of the medians (default 2)
#   --timeout   seconds per run before it is stopped and recorded as "timeout" (default 1800)
#   --keep      keep the runs already in OUT (those with a summary.json) instead of running them again
#   --aggregate-only  run nothing: only rewrite scaling.csv and scaling.json from the runs in OUT (needs
#               python3; a machine without it runs the study, and this step is done later elsewhere)
# Writes into OUT: one folder per run ROBOT-BACKEND-S (summary.json, trajectory.csv, run.json with the
# exit status and wall time; the log beside it as ROBOT-BACKEND-S.log), then, over every run in OUT,
# scaling.csv and scaling.json (one row per run: robot, backend, size, dofs, contact_variables,
# steps_timed, the median ms of assembly, factorization, free_motion, collision, compliance (W), qpcc,
# correction and step, the QPCC statuses, and status ok | failed | timeout), and machine.txt.
# Plot: paper/make_figures.sh --scaling-dir OUT [OTHER_OUT ...]   (fig_scaling_phases.png)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
softinv=$here/../build/apps/softinv
out=$here/scaling
backends=""
robots="trunk-cup fingers"
sizes=""
caps=()
steps=6
warm_up=2
timeout_s=1800
keep=0
aggregate_only=0
positional=()
while [ $# -gt 0 ]; do
  case "$1" in
    --softinv) softinv=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --backends) backends=$2; shift 2 ;;
    --robots) robots=$2; shift 2 ;;
    --sizes) sizes=$2; shift 2 ;;
    --max-size) caps+=("$2"); shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --warm-up) warm_up=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    --aggregate-only) aggregate_only=1; shift ;;
    -h|--help) sed -n '2,28p' "$0"; exit 0 ;;
    -*) echo "scaling.sh: unknown option $1" >&2; exit 2 ;;
    *) positional+=("$1"); shift ;;
  esac
done
[ ${#positional[@]} -ge 1 ] && softinv=${positional[0]}
[ ${#positional[@]} -ge 2 ] && out=${positional[1]}
[ ${#positional[@]} -ge 3 ] && steps=${positional[2]}
[ "$aggregate_only" = 1 ] || [ -x "$softinv" ] || { echo "scaling.sh: no softinv binary at $softinv" >&2; exit 2; }
[ "$steps" -gt "$warm_up" ] || { echo "scaling.sh: --steps must exceed --warm-up" >&2; exit 2; }
mkdir -p "$out"
if [ "$aggregate_only" = 1 ]; then
  robots=""
elif [ -z "$backends" ]; then
  backends=$("$softinv" backends | awk '$3 == "yes" && $1 != "auto" {print $1}' || true)
  [ -n "$backends" ] || backends="cpu-ref cpu"
fi

# The largest size allowed for robot $1 on backend $2 (999999 when no --max-size applies).
max_size() {
  local cap r b s limit=999999
  for cap in "${caps[@]+"${caps[@]}"}"; do
    IFS=: read -r r b s <<< "$cap"
    if { [ "$r" = "$1" ] || [ "$r" = "*" ]; } && { [ "$b" = "$2" ] || [ "$b" = "*" ]; } && [ "$s" -lt "$limit" ]; then
      limit=$s
    fi
  done
  echo "$limit"
}

# One run: robot $1, backend $2, size $3.
run_one() {
  local dir="$out/$1-$2-$3" t0 rc=0 status=ok
  if [ "$keep" = 1 ] && [ -f "$dir/summary.json" ]; then echo "scaling: $1 size $3 on $2 kept"; return; fi
  rm -rf "$dir" && mkdir -p "$dir"
  echo "scaling: $1 size $3 on $2"
  t0=$(date +%s.%N)
  timeout "$timeout_s" "$softinv" run "$1" --size "$3" --steps "$steps" --backend "$2" --frame-every 0 \
    --out "$dir" > "$dir.log" 2>&1 || rc=$?
  [ "$rc" = 0 ] || { status=failed; [ "$rc" = 124 ] && status=timeout; echo "  ($status, exit $rc: see $dir.log)"; }
  printf '{"robot": "%s", "backend": "%s", "size": %s, "steps": %s, "warm_up": %s, "exit": %s, "status": "%s", "wall_s": %s}\n' \
    "$1" "$2" "$3" "$steps" "$warm_up" "$rc" "$status" "$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN {printf "%.1f", b - a}')" > "$dir/run.json"
}

for robot in $robots; do
  for backend in $backends; do
    list=$sizes
    if [ -z "$list" ]; then
      list="1 2 4 8 16"
      case "$backend" in gpu-*) list="$list 32" ;; esac
    fi
    limit=$(max_size "$robot" "$backend")
    for s in $list; do
      if [ "$s" -gt "$limit" ]; then echo "scaling: $robot size $s on $backend left out (--max-size $limit)"; continue; fi
      run_one "$robot" "$backend" "$s"
    done
  done
done

[ "$aggregate_only" = 1 ] || { lscpu | grep -E '^(Model name|CPU\(s\)|Thread|Core)' || true; nvidia-smi -L 2>/dev/null || echo "GPU: none"
  "$softinv" backends || true; echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"; } > "$out/machine.txt"

# scaling.csv and scaling.json over every run folder in $out.
if ! command -v python3 > /dev/null; then
  echo "scaling.sh: no python3 here: run paper/scaling.sh --aggregate-only --out $out where there is one" >&2
  exit 0
fi
python3 - "$out" <<'EOF'
import csv, json, os, statistics, sys
out = sys.argv[1]
phases = ["assembly", "factorization", "free_motion", "collision", "compliance", "qpcc", "correction", "step"]
rows = []
for d in sorted(os.listdir(out)):
    meta_path = os.path.join(out, d, "run.json")
    if not os.path.exists(meta_path):
        continue
    meta = json.load(open(meta_path))
    row = {k: meta[k] for k in ("robot", "backend", "size", "status")}
    summary_path, traj_path = os.path.join(out, d, "summary.json"), os.path.join(out, d, "trajectory.csv")
    if os.path.exists(summary_path) and os.path.exists(traj_path):
        summary = json.load(open(summary_path))
        steps = [r for r in csv.DictReader(open(traj_path)) if int(r["step"]) > meta["warm_up"]]
        row.update(dofs=summary["dofs"], steps_timed=len(steps),
                   contact_variables=round(statistics.mean(3 * int(r["contacts"]) for r in steps), 1) if steps else 0)
        for p in phases:
            row[p + "_ms"] = round(statistics.median(float(r[p + "_ms"]) for r in steps), 4) if steps else None
        row["qpcc_status"] = ";".join(sorted({r["qpcc_status"] for r in steps}))
        if summary.get("nan_detected"):
            row["status"] = "failed"
    row["wall_s"] = meta["wall_s"]
    rows.append(row)
rows.sort(key=lambda r: (r["robot"], r["backend"], r["size"]))
keys = ["robot", "backend", "size", "dofs", "contact_variables", "steps_timed"] + [p + "_ms" for p in phases] + \
       ["qpcc_status", "status", "wall_s"]
with open(os.path.join(out, "scaling.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=keys)
    w.writeheader()
    for r in rows:
        w.writerow({k: r.get(k, "") for k in keys})
json.dump(rows, open(os.path.join(out, "scaling.json"), "w"), indent=1)
print(f"scaling: {len(rows)} runs in {out}/scaling.csv and scaling.json")
EOF
