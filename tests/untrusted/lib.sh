# Shared checks of the untrusted-input suite (tests/untrusted/run.sh sources this, then each
# case file). Every hostile input must end, within 5 s and 256 MB, either refused (non-zero
# exit, no signal, exactly one line on stderr of at most 400 characters without control
# characters, naming the input, nothing left at the output path) or accepted with exit 0.
# Time and memory come from GNU time (tools/install-deps.sh installs it).

max_kib=$((256 * 1024))
max_secs=5
passed=0 failed=0
ok() { echo "ok   $1"; passed=$((passed + 1)); }
bad() { echo "FAIL $1"; failed=$((failed + 1)); }

# Runs COMMAND... with stdout, stderr, seconds and peak KiB in $work/{out,err,secs,kib}; sets rc.
# timeout kills after 20 s so a hang fails the case instead of the suite.
measure() {
  /usr/bin/time -o "$work/time" -f '%e %M' timeout -s KILL 20 "$@" >"$work/out" 2>"$work/err"
  rc=$?
  read -r secs kib <<<"$(tail -n 1 "$work/time")"
  # GNU time writes "Command terminated by signal N" above its figures.
  if grep -q 'terminated by signal' "$work/time"; then
    rc=$((128 + $(sed -n 's/.*terminated by signal \([0-9]*\).*/\1/p' "$work/time")))
  fi
}

# The bounds every run must keep; prints why not (empty when kept).
bounds() {
  local why=""
  if [ "$rc" -ge 124 ]; then why="$why killed or timed out (rc $rc)"; fi
  if awk -v s="$secs" -v m="$max_secs" 'BEGIN { exit !(s > m) }'; then why="$why took ${secs} s"; fi
  if [ "$kib" -ge "$max_kib" ]; then why="$why peak ${kib} KiB"; fi
  echo "$why"
}

# refused DESCRIPTION NAME OUTPUT COMMAND...: NAME must appear in the one stderr line; OUTPUT
# (may be empty) must not exist afterwards, nor any temporary file beside it.
refused() {
  local d=$1 name=$2 out=$3 why
  shift 3
  [ -n "$out" ] && rm -rf "$out"
  local before=""
  [ -n "$out" ] && before=$(ls -A "$(dirname "$out")" 2>/dev/null)
  measure "$@"
  why=$(bounds)
  [ "$rc" -eq 0 ] && why="$why exit 0"
  [ "$(wc -l <"$work/err")" -eq 1 ] || why="$why stderr has $(wc -l <"$work/err") lines"
  [ "$(wc -c <"$work/err")" -le 401 ] || why="$why stderr line of $(wc -c <"$work/err") bytes"
  if LC_ALL=C grep -q '[[:cntrl:]]' <(tr -d '\n' <"$work/err"); then why="$why control characters on stderr"; fi
  grep -qF -- "$name" "$work/err" || why="$why message does not name $name"
  if [ -n "$out" ]; then
    [ ! -e "$out" ] && [ ! -L "$out" ] || why="$why left $out"
    local after
    after=$(ls -A "$(dirname "$out")" 2>/dev/null)
    [ "$before" = "$after" ] || why="$why left files beside the output"
  fi
  if [ -n "$why" ]; then bad "$d:$why: $(head -c 300 "$work/err")"; else ok "$d: $(cat "$work/err")"; fi
}

# accepted DESCRIPTION COMMAND...: exit 0 within the bounds.
accepted() {
  local d=$1 why
  shift
  measure "$@"
  why=$(bounds)
  [ "$rc" -eq 0 ] || why="$why exit $rc: $(head -c 300 "$work/err")"
  if [ -n "$why" ]; then bad "$d:$why"; else ok "$d"; fi
}

# no_leak DESCRIPTION FILE SECRET: FILE (an output) does not contain SECRET.
no_leak() {
  if [ -e "$2" ] && grep -qaF -- "$3" "$2"; then bad "$1: the output holds $3"; else ok "$1"; fi
}
