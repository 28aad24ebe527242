# Sourced by the experiment scripts that train into a runs folder
# (ablation.sh, change.sh, fields.sh, improved.sh, scale.sh): their command
# line, [--publish] [RUNS_DIR] or --help, their C build, and their runs
# folder, which must be new,
# empty, or one the same script made (its marker file .NAME-runs): nothing
# in a folder of anyone else's is read, moved or deleted; the job runner;
# the random field and experiment file of a set (ablation.sh, scale.sh).

# abspath P: P made absolute against the caller's working directory.
abspath() { case "$1" in /*) printf '%s\n' "$1" ;; *) printf '%s/%s\n' "$PWD" "$1" ;; esac; }

# runs_args NAME SCRIPT DEFAULT_DIR ARG...: sets PUBLISH (0 or 1) and OUT
# (absolute); --help prints SCRIPT's opening comment and exits 0; a bad
# command line exits 2 with a message.
runs_args() {
  local name=$1 script=$2 def=$3 a
  shift 3
  local dirs=()
  PUBLISH=0
  for a in "$@"; do
    case "$a" in
      --publish) PUBLISH=1 ;;
      -h|--help) sed -n '2,/^set -euo/p' "$script" | grep '^#' | sed 's/^# \{0,1\}//'; exit 0 ;;
      -*) echo "$name: unknown option '$a' (usage: $name.sh [--publish] [RUNS_DIR])" >&2; exit 2 ;;
      *) dirs+=("$a") ;;
    esac
  done
  [ ${#dirs[@]} -le 1 ] || { echo "$name: one RUNS_DIR at most (usage: $name.sh [--publish] [RUNS_DIR])" >&2; exit 2; }
  OUT="$(abspath "${dirs[0]:-$def}")"
}

# runs_build NAME PROGRAM...: BUILD, the C build (COV_BUILD_DIR, default
# build/, made absolute); exits 1 naming the first PROGRAM its bin/ lacks.
runs_build() {
  local name=$1 p
  shift
  BUILD="$(abspath "${COV_BUILD_DIR:-$ROOT/build}")"
  for p in "$@"; do
    [ -x "$BUILD/bin/$p" ] || { echo "$name: $BUILD/bin/$p is missing: run 'bash scripts/setup.sh' first" >&2; exit 1; }
  done
}

# runs_dir_check NAME: exits 2 unless OUT is absent, an empty folder, or a
# folder with NAME's marker.
runs_dir_check() {
  if [ -e "$OUT" ] && [ ! -d "$OUT" ]; then
    echo "$1: $OUT is not a folder" >&2
    exit 2
  fi
  if [ -d "$OUT" ] && [ ! -f "$OUT/.$1-runs" ] && [ -n "$(ls -A "$OUT")" ]; then
    echo "$1: $OUT holds files this script did not make: choose a new or empty folder" >&2
    exit 2
  fi
}

# runs_dir_make NAME: OUT and its marker.
runs_dir_make() {
  mkdir -p "$OUT"
  touch "$OUT/.$1-runs"
}

# run_jobs FILE JOBS: every line of FILE, a shell command, run by bash, JOBS
# at a time. Lines are taken whole (xargs -d: no quote or blank processing
# of its own), so the quoted paths in them may hold blanks. Sets RAN to the
# results pages' words for what this call ran (its wall time, how many runs,
# how many at a time, or that every run was complete).
run_jobs() {
  local t0 n
  t0=$(date +%s)
  n=$(wc -l <"$1")
  [ -s "$1" ] && xargs -d '\n' -P "$2" -I{} bash -c '{}' <"$1"
  if [ "$n" -gt 0 ]; then
    RAN="$(($(date +%s) - t0)) s of wall time for the $n runs trained this time, $2 at a time"
  else
    RAN="this call trained none: every run was complete"
  fi
}

# random_field_ini NAME SET K N NX NY NZ FOV EPISODES MAX_STEPS GAMMA ALPHA
#                  TILES EVERY EVAL_MAX_STEPS:
# field K of experiments/random_fields.py for N drones into
# OUT/fields/SET-K.csv (written aside, then moved: a draw that failed
# half-way is never taken for a field), and the experiment that trains on
# it (method = improved, the global reward, 50 evaluation starts) into
# OUT/SET-K.ini, whose path it sets in INI. An experiment file already there
# that differs is refused (exit 2): its runs were of another one.
# With a 16th argument PARTS (a number): the experiment is for a team trained
# on random fields (the caller adds --field random --set
# fields.parts_min=PARTS: fields of PARTS .. N footprints, a new one every
# episode) with the terms of a field never seen (experiments/fields-*.ini's:
# cells = 0, relative = 1, unseen = 1, recent = 6; tiles unused); its field
# K is the target, evaluated with --ckpt.
random_field_ini() {
  local name=$1 set=$2 k=$3 n=$4 nx=$5 ny=$6 nz=$7 fov=$8 eps=$9 maxs=${10} gamma=${11} \
        alpha=${12} tiles=${13} every=${14} evmax=${15} parts=${16:-}
  local field="$OUT/fields/$set-$k.csv"
  mkdir -p "$OUT/fields"
  [ -f "$field" ] || { python3 "$ROOT/experiments/random_fields.py" "$k" "$n" "$nx" "$ny" "$nz" "$fov" >"$field.tmp" &&
                       mv "$field.tmp" "$field"; }
  INI="$OUT/$set-$k.ini"
  # without PARTS the field's own tables (the cells' tilings), else the
  # terms of a field never seen
  local how="" terms="tiles = $tiles"
  if [ -n "$parts" ]; then
    how="trained on random fields of $parts .. $n parts (--field random --set fields.parts_min=$parts)"
    terms="cells = 0
relative = 1
unseen = 1
recent = 6"
  fi
  printf '%s\n' "# experiments/$name.sh: set $set, field $k (random_fields.py $k $n $nx $ny $nz $fov)${how:+,}" \
    ${how:+"# $how"} \
    "[experiment]" "name = $name-$set-$k" "episodes = $eps" "seed = 1" \
    "[world]" "size_x = $nx" "size_y = $ny" "size_z = $nz" "drones = $n" "fov_deg = $fov" \
    "field = fields/$set-$k.csv" "max_steps = $maxs" \
    "[learning]" "method = improved" "gamma = $gamma" "reward = global" \
    "[improved]" "alpha = $alpha" "$terms" \
    "[evaluation]" "every = $every" "starts = 50" "max_steps = $evmax" >"$INI.new"
  if [ -f "$INI" ] && ! cmp -s "$INI" "$INI.new"; then
    echo "$name: $INI differs from what this script would write now (another grid, episodes or keys): choose a new RUNS_DIR" >&2
    rm -f "$INI.new"
    exit 2
  fi
  mv "$INI.new" "$INI"
}
