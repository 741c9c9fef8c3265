#!/usr/bin/env bash
# Voronoi cells of the same uniform random points by vorocage, CGAL (exact
# predicates, inexact constructions) and voro++, in one run, several
# repetitions: median wall time of each phase, peak memory and bytes a
# point, and the ratios both ways: one thread against one thread (vorocage
# with RAYON_NUM_THREADS=1; the peers are single-threaded) and all of
# vorocage's threads against the peers' best.
#
#   bash benches/compare.sh [N ...]          (default: 100000 1000000)
#   REPS=5 bash benches/compare.sh 100000
#   RADII=0.3:0.2 bash benches/compare.sh    Laguerre cells of spheres with
#                                            log-normal radii (MEDIAN:SIGMA):
#                                            CGAL's regular triangulation and
#                                            voro++'s container_poly
#
# Needs validation/bin (bash validation/build.sh) and a release build. Each
# tool reads the same point file (side N^(1/3), so the mean spacing is 1,
# where voro++'s absolute tolerances are meant to work) and writes all cells
# (volume and neighbours) to /dev/null; times are the tools' own phase
# timings, wall and peak resident memory from /usr/bin/time. voro++ runs
# free cells in its usual set-up (container = bounding box, hull cells cut
# by its walls): faster for it than the padded container the cross-checks
# use to see unbounded cells.
set -euo pipefail
cd "$(dirname "$0")/.."
REPS=${REPS:-3}
SIZES=${*:-100000 1000000}
BIN=validation/bin
VOROCAGE=target/release/vorocage
[ -x "$VOROCAGE" ] || cargo build --release --quiet
RADII=${RADII:-}
CGAL=cgal_cells
SPHERES=()
if [ -n "$RADII" ]; then
    CGAL=cgal_laguerre
    SPHERES=(--radii)
fi
for tool in $CGAL voro_cells; do
    [ -x "$BIN/$tool" ] || { echo "missing $BIN/$tool: run bash validation/build.sh" >&2; exit 1; }
done
[ -x /usr/bin/time ] || { echo "needs /usr/bin/time (apt-get install time)" >&2; exit 1; }
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

median() { sort -g | awk '{a[NR]=$1} END {if (NR == 0) print "-"; else if (NR % 2) print a[(NR+1)/2]; else print (a[NR/2]+a[NR/2+1])/2}'; }

# run NAME MODE N COMMAND...: one repetition; appends "name mode n phase value" rows.
run() {
    local name=$1 mode=$2 n=$3
    shift 3
    /usr/bin/time -f "wall %e peak %M" -o "$WORK/time" "$@" > /dev/null 2> "$WORK/err" || {
        echo "$name $mode $n failed:" >&2; cat "$WORK/err" >&2; return 0; }
    # Phase timings printed by the tools: "timing PHASE: X s".
    sed -n 's/^timing \([a-z ]*\): \([0-9.]*\) s.*/\1 \2/p' "$WORK/err" | tr ' ' '_' | sed 's/_\([0-9.]*\)$/ \1/' |
        while read -r phase value; do echo "$name $mode $n $phase $value"; done >> "$WORK/rows"
    read -r _ wall _ peak < "$WORK/time"
    echo "$name $mode $n wall $wall" >> "$WORK/rows"
    echo "$name $mode $n peak_MiB $(awk -v k="$peak" 'BEGIN {printf "%.0f", k / 1024}')" >> "$WORK/rows"
}

: > "$WORK/rows"
for n in $SIZES; do
    side=$(awk -v n="$n" 'BEGIN {printf "%.17g", n ^ (1 / 3)}')
    pts="$WORK/u$n.txt"
    "$VOROCAGE" generate uniform --n "$n" --side "$side" --seed 1 ${RADII:+--radii "$RADII"} --out "$pts"
    for rep in $(seq "$REPS"); do
        echo "N = $n, repetition $rep of $REPS" >&2
        run vorocage free "$n" "$VOROCAGE" voronoi "$pts" "${SPHERES[@]}" --timings --format table
        run vorocage-1t free "$n" env RAYON_NUM_THREADS=1 "$VOROCAGE" voronoi "$pts" "${SPHERES[@]}" --timings --format table
        run cgal free "$n" "$BIN/$CGAL" "$pts"
        run voro++ free "$n" "$BIN/voro_cells" "${SPHERES[@]}" --clip "$pts"
        run vorocage periodic "$n" "$VOROCAGE" voronoi "$pts" "${SPHERES[@]}" --box "$side" --timings --format table
        run vorocage-1t periodic "$n" env RAYON_NUM_THREADS=1 "$VOROCAGE" voronoi "$pts" "${SPHERES[@]}" --box "$side" --timings --format table
        run cgal periodic "$n" "$BIN/$CGAL" --box "$side" "$pts"
        run voro++ periodic "$n" "$BIN/voro_cells" "${SPHERES[@]}" --box "$side" "$pts"
    done
done

echo
echo "Medians of $REPS runs (s; peak resident memory in MiB and bytes a point); ratios are the"
echo "peer's wall time over vorocage's: on one thread each (1t), and over vorocage on all $(nproc) cores (all)"
printf '%-9s %-9s %-12s %-12s %-10s %-10s %-9s %-8s %-9s %s\n' N mode tool triangulate cells wall peak B/point ratio_1t ratio_all
for n in $SIZES; do
    for mode in free periodic; do
        wall_of() { awk -v t="$1" -v n="$n" -v m="$mode" '$1 == t && $2 == m && $3 == n && $4 == "wall" {print $5}' "$WORK/rows" | median; }
        ours=$(wall_of vorocage)
        ours1=$(wall_of vorocage-1t)
        for tool in vorocage vorocage-1t cgal voro++; do
            get() { awk -v t="$tool" -v n="$n" -v m="$mode" -v p="$1" '$1 == t && $2 == m && $3 == n && $4 == p {print $5}' "$WORK/rows" | median; }
            tri=$(get triangulate)
            [ "$tri" = "-" ] && tri=$(get insert)
            cells=$(get cells)
            [ "$cells" = "-" ] && cells=$(get periodic_cells)
            wall=$(get wall)
            peak=$(get peak_MiB)
            ratio() { awk -v a="$wall" -v b="$1" 'BEGIN {if (a == "-" || b == "-" || b == 0) print "-"; else printf "%.2f", a / b}'; }
            bytes=$(awk -v p="$peak" -v n="$n" 'BEGIN {if (p == "-") print "-"; else printf "%.0f", p * 1048576 / n}')
            printf '%-9s %-9s %-12s %-12s %-10s %-10s %-9s %-8s %-9s %s\n' "$n" "$mode" "$tool" "$tri" "$cells" "$wall" "$peak" "$bytes" "$(ratio "$ours1")" "$(ratio "$ours")"
        done
    done
done
