# Sourced by the experiment scripts that train into a runs folder
# (ablation.sh, change.sh, fields.sh, scale.sh): their command line,
# [--publish] [RUNS_DIR] or --help, and their runs folder, which must be new,
# empty, or one the same script made (its marker file .NAME-runs): nothing
# in a folder of anyone else's is read, moved or deleted.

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
# of its own), so the quoted paths in them may hold blanks.
run_jobs() {
  [ -s "$1" ] || return 0
  xargs -d '\n' -P "$2" -I{} bash -c '{}' <"$1"
}
