#!/usr/bin/env bash
# CasADi + IPOPT against apex on one lap (README.md beside this file).
#
#   benches/casadi/run.sh            Mugello, ds = 5 m, battery on, 3 runs each
#
# Environment: TRACK (a track file apex reads), DS (mesh step [m]), RUNS
# (solves of each solver, alternating; medians are reported), APEX (an apex
# binary to use instead of building target/release/apex), WORK (scratch
# directory, default $TMPDIR/apex-casadi or /tmp/apex-casadi).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
track=${TRACK:-$root/../shared/tracks/Mugello.kappa.csv}
ds=${DS:-5}
runs=${RUNS:-3}
work=${WORK:-${TMPDIR:-/tmp}/apex-casadi}
venv=$work/venv
mkdir -p "$work"

# CasADi (with IPOPT and MUMPS inside its wheel) in a venv of its own.
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet --disable-pip-version-check -r "$here/requirements.txt"
py=$venv/bin/python

if [ -z "${APEX:-}" ]; then
    (cd "$root" && cargo build --release --quiet -p apex-cli)
    APEX=$root/target/release/apex
fi

# The exact curvature profile of apex's mesh: the script's input.
"$APEX" track export "$track" --ds "$ds" --out "$work/profile.csv"

"$py" -c 'import casadi as ca; x = ca.SX.sym("x")
ca.nlpsol("s", "ipopt", {"x": x, "f": x * x}, {"ipopt": {"print_level": 5}})(x0=1)' |
    grep "This is Ipopt" || true

"$py" "$here/compare.py" --apex "$APEX" --track "$track" --profile "$work/profile.csv" \
    --ds "$ds" --runs "$runs" --work "$work"
