#!/usr/bin/env bash
# Runs one cargo-fuzz target for a while (docs/fuzzing.md).
#
#   fuzz/run.sh TARGET [SECONDS]
#
# The corpus and crash artefacts live outside the repository, under
# $APEX_FUZZ_DIR (default /tmp/apex-fuzz): seeds are taken from tracks/,
# experiments/ and, when it is beside the checkout, ../shared/tracks/
# (never copied into the repository).
set -euo pipefail
cd "$(dirname "$0")"
target=${1:?usage: fuzz/run.sh TARGET [SECONDS]}
seconds=${2:-600}
work=${APEX_FUZZ_DIR:-/tmp/apex-fuzz}
corpus=$work/corpus/$target
artifacts=$work/artifacts/$target
mkdir -p "$corpus" "$artifacts"
shared=../../shared/tracks

seed() { [ -f "$1" ] && head -c "${2:-200000}" "$1" > "$corpus/seed-$(basename "$1")" || true; }
if [ -z "$(ls -A "$corpus")" ]; then
    case $target in
        centerline_csv)
            awk 'BEGIN { print "# x_m,y_m,w_tr_right_m,w_tr_left_m";
                 for (i = 0; i < 60; i++) { a = 6.283185307 * i / 60;
                 printf "%.4f,%.4f,5.0,5.0\n", 100 * cos(a), 100 * sin(a) } }' > "$corpus/seed-circle.csv"
            seed "$shared/Monza.csv" 4000 ;;
        profile_csv)
            seed ../tracks/oval.kappa.csv 3000; seed ../tracks/handling.kappa.csv 3000
            seed "$shared/Mugello.kappa.csv" 3000 ;;
        fastest_lap_xml)
            seed "$shared/mugello.xml" 20000; seed "$shared/mugello_3d.xml" 20000 ;;
        track_toml)
            seed ../tracks/oval.toml; seed ../tracks/handling.toml ;;
        car_toml)
            printf '[chassis]\nmass_kg = 1100.0\n[motor]\ntype = "ConstantEfficiency"\nefficiency = 0.95\n' > "$corpus/seed-partial.toml"
            [ -f "$work/car.toml" ] && cp "$work/car.toml" "$corpus/seed-car.toml" ;;
        manifest)
            for m in ../experiments/*.toml; do
                sed 's#^path = .*#path = "t.csv"#' "$m" > "$corpus/seed-$(basename "$m")"
            done ;;
        *) echo "unknown target $target" >&2; exit 2 ;;
    esac
fi
exec cargo +nightly fuzz run "$target" "$corpus" -- \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -artifact_prefix="$artifacts/" -print_final_stats=1
