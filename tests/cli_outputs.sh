#!/usr/bin/env bash
# Runs every subcommand of the README and each family of its flags, at
# small sizes (a few seconds each), with one vorocage binary, writing every
# output file, standard output, standard error and exit code into DIR. Two
# binaries (say before and after a change that should not change
# behaviour) are then compared with `diff -r DIR1 DIR2`: wall times and
# memory figures are masked, everything else must agree byte for byte.
#
#     bash tests/cli_outputs.sh BINARY DIR
set -u
if [ $# -ne 2 ]; then
    echo "usage: $0 BINARY DIR" >&2
    exit 2
fi
bin="$(realpath "$1")"
mkdir -p "$2"
cd "$2" || exit 1
rm -rf ./*

# run NAME ARGS...: one command, its streams in NAME.out and NAME.err, its
# exit code in NAME.code.
run() {
    local name=$1
    shift
    "$bin" "$@" >"$name.out" 2>"$name.err"
    echo $? >"$name.code"
}

# Generated inputs (generate: every family, radii, perturbation, --out).
for family in uniform sc bcc fcc sphere near-duplicates cage-cluster; do
    run "generate-$family" generate "$family" --n 300 --cells 3 --out "$family.txt"
done
run generate-stdout generate uniform --n 50 --seed 4 --side 3 --perturb 1e-3
run generate-radii generate uniform --n 400 --side 6 --radii 0.3:0.2 --out spheres.txt
run generate-2d generate uniform --n 400 --side 5 --out uniform-side5.txt
awk '!/^#/ {print $1, $2}' uniform-side5.txt >planar.txt

# voronoi: formats, boxes, tilts, 2D, parts, blocks, radii, errors.
for format in text table json csv; do
    run "voronoi-$format" voronoi uniform.txt --format "$format"
done
run voronoi-stdout-out voronoi bcc.txt --out voronoi-bcc.txt
run voronoi-cube voronoi uniform.txt --box 1 --format table
run voronoi-cuboid voronoi uniform.txt --box 1 1.2 0.9 --format json
run voronoi-tilt voronoi uniform.txt --box 1 --tilt 0.2 -0.1 0.15 --format table
run voronoi-lattice-box voronoi fcc.txt --box 1 --format table
run voronoi-2d voronoi planar.txt --dim 2 --format table
run voronoi-2d-square voronoi planar.txt --dim 2 --box 5 --format json
run voronoi-2d-rect voronoi planar.txt --dim 2 --box 5 5.5 --format csv
run voronoi-2d-tilt voronoi planar.txt --dim 2 --box 5 --tilt 1.5 --format table
run voronoi-stream voronoi uniform.txt --stream --format table
run voronoi-stream-box voronoi uniform.txt --stream --box 1
for k in 1 2 3; do
    run "voronoi-block-$k" voronoi uniform.txt --block "$k/3" --format table --out "block-$k.txt"
done
run merge-cells merge-cells block-3.txt block-1.txt block-2.txt --out merged.txt
run merge-cells-stdout merge-cells block-1.txt block-2.txt block-3.txt
run merge-cells-missing merge-cells block-1.txt block-2.txt
run voronoi-naive voronoi uniform.txt --naive-predicates --format table
run voronoi-timings voronoi uniform.txt --timings --out timed.txt
run voronoi-radii voronoi spheres.txt --radii --format table
run voronoi-radii-box voronoi spheres.txt --radii --box 6 --format json
run voronoi-radii-tilt voronoi spheres.txt --radii --box 6 --tilt 0.5 0.2 -0.3 --format table
run voronoi-radii-2d voronoi planar.txt --radii --dim 2
run voronoi-four-columns voronoi spheres.txt
run voronoi-duplicates voronoi near-duplicates.txt
printf '0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 1\n0.3 0.3 0.3\n' >duplicate.txt
run voronoi-duplicate voronoi duplicate.txt
printf '0 0 0\n1 0 x\n' >malformed.txt
run voronoi-malformed voronoi malformed.txt
run voronoi-bad-box voronoi uniform.txt --box 1 -2 3
run voronoi-bad-tilt voronoi uniform.txt --box 1 --tilt 0.1
run voronoi-2d-three-sides voronoi planar.txt --dim 2 --box 1 2 3
run voronoi-2d-stream voronoi planar.txt --dim 2 --stream
run voronoi-tilt-stream voronoi uniform.txt --box 1 --tilt 0.1 0 0 --stream
run voronoi-block-json voronoi uniform.txt --block 1/2 --format json
run voronoi-block-too-many voronoi duplicate.txt --block 1/9
run voronoi-bad-out voronoi uniform.txt --out no-such-folder/cells.txt
run voronoi-missing voronoi no-such-file.txt

# ensemble: each method, 2D, shards and merge, resume, saved clusters,
# method options and their errors.
for method in cage park droproll; do
    run "ensemble-$method" ensemble --method "$method" --clusters 6 --bootstrap 50 --out "ens-$method.json"
done
run ensemble-mcm ensemble --method mcm --clusters 2 --shells 2 --gas 60 --bootstrap 20 --out ens-mcm.json
run ensemble-mcm-paper ensemble --method mcm --protocol paper --clusters 1 --shells 1 --gas 30 \
    --step 0.02 --sweeps 200 --overlap 1e-9 --contact-tol 1e-3 --out ens-mcm-paper.json
run ensemble-park-2d ensemble --method park --dim 2 --clusters 6 --seed 3 --out ens-park-2d.json
run ensemble-droproll-drops ensemble --method droproll --drops 40 --clusters 3 --threads 1 \
    --save-clusters 2 --out ens-droproll-drops.json
run ensemble-resume ensemble --method cage --clusters 6 --bootstrap 50 --out ens-cage.json
for k in 1 2; do
    run "ensemble-shard-$k" ensemble --method park --clusters 6 --seed 7 --shard "$k/2" --out "shard-$k.json"
done
run merge merge shard-2.jsonl shard-1.jsonl --out merged-park.json
run merge-one-shard merge shard-1.jsonl --out merged-short.json
run ensemble-drops-cage ensemble --method cage --drops 10 --clusters 2
run ensemble-bad-step ensemble --method mcm --step 2 --clusters 1
run ensemble-bad-shard ensemble --method cage --shard 3/2 --clusters 2

# packing: equal, bidisperse, log-normal and given sizes; errors.
run packing packing --n 64 --seed 2 --out pack.json
run packing-bidisperse packing --n 40 --bidisperse 1.4:0.5 --threads 1 --out pack-bi.json
run packing-lognormal packing --n 40 --dist lognormal:0.2 --out pack-ln.json
printf '# sizes\n1 1.1 0.9 1.2\n' >diameters.txt
for _ in $(seq 9); do echo '1 1.1 0.9 1.2' >>diameters.txt; done
run packing-diameters packing --diameters diameters.txt --out pack-d.json
run packing-diameters-n packing --diameters diameters.txt --n 50 --out pack-dn.json
printf '1 -2\n' >bad-diameters.txt
run packing-bad-diameters packing --diameters bad-diameters.txt --out pack-bad.json
run packing-small packing --n 8
run packing-bad-dist packing --n 40 --dist normal:0.2

# analyze: the packing's XYZ, its JSON, boxes, options, frames, outputs.
run analyze analyze pack.xyz --out analysis.json --per-sphere spheres.csv
run analyze-json analyze pack.json
run analyze-tol analyze pack.xyz --contact-tol 1e-6 --bootstrap 0
run analyze-laguerre analyze pack-bi.xyz --cells laguerre --out analysis-bi.json
run analyze-voronoi analyze pack-bi.xyz --cells voronoi
run analyze-box analyze pack.xyz --box 4.5
run analyze-tilt analyze pack.xyz --box 4.5 4.5 4.5 --tilt 0.3 0 0
run analyze-finite analyze pack.xyz --finite --margin 1 --out analysis-finite.json
run analyze-soft analyze pack.xyz --soft --diameter 1.05
cat pack.xyz pack.xyz >two-frames.xyz
run analyze-frames analyze two-frames.xyz --frames all --out frames.json --per-sphere frames.csv
run analyze-first-frame analyze two-frames.xyz
run analyze-no-frames analyze two-frames.xyz --frames 5:9
run analyze-columns analyze uniform.txt
run analyze-columns-diameter analyze uniform.txt --diameter 0.05 --finite
run analyze-bad-tol analyze pack.xyz --contact-tol 2
run analyze-bad-margin analyze pack.xyz --margin=-1
run analyze-bad-cells analyze pack.xyz --cells power

# report: from the saved results (regrowing only what it pictures).
run report report --from ens-cage.json ens-park.json ens-droproll.json ens-mcm.json pack.json \
    --reference pack.xyz --reference-label "the packing again" --fit-through 4:0.55 --out rep
run report-labels report --reference pack.xyz --reference-label a --reference-label b --out rep2
run report-2d-only report --dim 2 --out rep3

# verify: the built-in checks (no cross-checks: no validation programs here).
run verify verify --against no-such-folder
run verify-builtin verify

# help and version.
run help --help
run version --version
for sub in voronoi ensemble packing analyze report merge merge-cells generate verify; do
    run "help-$sub" "$sub" --help
done

# Wall times and memory vary from run to run: masked in what is printed
# and in the report's tables.
find . -type f \( -name '*.out' -o -name '*.err' -o -name '*.md' -o -name '*.csv' -o -name '*.svg' \) -print0 |
    xargs -0 sed -i -E \
        -e 's/[0-9]+(\.[0-9]+)? s\b/_ s/g' \
        -e 's/peak memory so far [0-9?]+ MiB/peak memory so far _ MiB/g'
# Ensemble logs are in the order clusters finished: compared sorted.
for log in *.jsonl; do
    sort -o "$log" "$log"
done
# The figure of error against wall time is all timings.
for f in rep/error-time.csv rep/error-time.svg; do
    [ -e "$f" ] && echo "timings: not compared" >"$f"
done
