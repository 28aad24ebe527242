#!/bin/sh
# covce end to end: --help, a known game's output (chicken embedded in six
# actions, uCE 10.5 with P = 1/4, 1/4, 1/2), a single drone, the non-optimal
# exit (--max-pivots 1), and every kind of bad input: exit 2 with a message
# naming what is wrong and where.
# usage: covce_cli.sh PATH/TO/covce
set -u
covce=$1
tmp=${TMPDIR:-/tmp}/covce_cli.$$
mkdir -p "$tmp" || exit 1
trap 'rm -rf "$tmp"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# expect NAME STATUS STDERR_PATTERN [covce args...] < input
expect() {
    name=$1 want=$2 pattern=$3
    shift 3
    "$covce" "$@" >"$tmp/out" 2>"$tmp/err"
    got=$?
    [ "$got" -eq "$want" ] || fail "$name: exit $got, wanted $want ($(cat "$tmp/err"))"
    if [ -n "$pattern" ]; then
        grep -q -- "$pattern" "$tmp/err" || fail "$name: stderr '$(cat "$tmp/err")' lacks '$pattern'"
        [ "$(wc -l <"$tmp/err")" -eq 1 ] || fail "$name: wanted one line on stderr"
        [ ! -s "$tmp/out" ] || fail "$name: wrote to stdout on failure"
    fi
}

# Chicken: actions 0 dare, 1 yield, 2..5 ruinous (-100 to all).
chicken() {
    awk 'BEGIN {
        split("0 7 2 6", r0); split("0 2 7 6", r1);
        printf "2\n";
        for (i = 0; i < 2; i++) {
            for (A = 0; A < 36; A++) {
                a0 = A % 6; a1 = int(A / 6);
                if (a0 > 1 || a1 > 1) v = -100; else { k = a0 * 2 + a1 + 1; v = (i == 0) ? r0[k] : r1[k] }
                printf "%s%s", v, (A % 6 == 5) ? "\n" : " ";
            }
        }
    }'
}

expect help 0 "" --help </dev/null
grep -q "^usage: covce" "$tmp/out" || fail "help: no usage line on stdout"

chicken >"$tmp/chicken"
expect chicken 0 "" <"$tmp/chicken"
awk 'function abs(x) { return x < 0 ? -x : x }
     NR == 1 { if (abs($1 - 10.5) > 1e-9) { print "objective " $1; bad = 1 } next }
     { A = NR - 2; want = (A == 7) ? 0.5 : (A == 1 || A == 6) ? 0.25 : 0;
       if (abs($1 - want) > 1e-9) { print "P(" A ") = " $1 ", wanted " want; bad = 1 } }
     END { if (NR != 37) { print NR " lines, wanted 37"; bad = 1 } exit bad }' "$tmp/out" ||
    fail "chicken: wrong output"

echo "1  3 1 4 1 5 9" >"$tmp/one"
expect single 0 "" <"$tmp/one"
[ "$(sed -n '1p;7p' "$tmp/out" | tr '\n' ' ')" = "9 1 " ] || fail "single: $(tr '\n' ' ' <"$tmp/out")"

expect iteration-limit 1 "solver status: iteration limit" --max-pivots 1 <"$tmp/chicken"
expect bland-start 0 "" --bland-after 0 <"$tmp/chicken"
head -n 1 "$tmp/out" | grep -q "^10.5" || fail "bland-start: objective $(head -n 1 "$tmp/out")"

# Bad input, each on its own.
expect empty 2 "stdin: empty input" </dev/null
printf ' \n\t \n' >"$tmp/blank"
expect blank 2 "stdin: empty input" <"$tmp/blank"
echo "abc" >"$tmp/in"; expect n-word 2 "token 1: expected the number of drones.*got 'abc'" <"$tmp/in"
echo "0" >"$tmp/in"; expect n-zero 2 "token 1: .*integer from 1 to" <"$tmp/in"
echo "99 1 2" >"$tmp/in"; expect n-large 2 "token 1: .*got '99'" <"$tmp/in"
echo "2.5 1 2" >"$tmp/in"; expect n-fraction 2 "token 1: .*got '2.5'" <"$tmp/in"
echo "1 1 2 3" >"$tmp/in"; expect too-few 2 "needs 6 payoffs after n, got 3" <"$tmp/in"
echo "1 1 2 3 4 5 6 7" >"$tmp/in"; expect extra 2 "token 8: extra number '7'" <"$tmp/in"
awk '{ for (i = 1; i <= NF; i++) if (++t == 17) $i = "abc"; print }' "$tmp/chicken" >"$tmp/in"
expect word 2 "token 17: expected a number, got 'abc'" <"$tmp/in"
echo "1 1 2 nan 4 5 6" >"$tmp/in"; expect nan 2 "token 4: payoffs must be finite, got 'nan'" <"$tmp/in"
echo "1 1 2 3 inf 5 6" >"$tmp/in"; expect inf 2 "token 5: payoffs must be finite" <"$tmp/in"
echo "1 1 2 3 4 1e999 6" >"$tmp/in"; expect overflow 2 "token 6: payoffs must be finite, got '1e999'" <"$tmp/in"
echo "1 1 2 3 4 5 6x" >"$tmp/in"; expect suffix 2 "token 7: expected a number, got '6x'" <"$tmp/in"
expect bad-option 2 "^covce: unknown option '--frobnicate' (see covce --help)$" --frobnicate <"$tmp/chicken"
expect bad-pivots 2 "--max-pivots: expected a non-negative integer" --max-pivots -3 <"$tmp/chicken"

if [ "$failures" -ne 0 ]; then
    echo "$failures covce check(s) failed"
    exit 1
fi
echo "covce: all checks passed"
