# Outputs (README, "The hdmc tool"): nothing planted at a temporary or final name is written
# through, nothing is written outside the output, and a failed run leaves nothing behind, the
# folders it made included. An existing OBJ folder keeps its other files, loses the frames beyond
# the new last one, and refuses the run when it holds another .obj file.
o="$work/o"
rm -rf "$o" && mkdir "$o"
"$hdmc" encode "$work/frames" "$work/s.hdmc" >/dev/null 2>&1
frames=$(ls "$work/frames" | wc -l)
that() { # that DESCRIPTION COMMAND...: the command's exit status is the verdict
  local d=$1
  shift
  if "$@" >/dev/null 2>&1; then ok "$d"; else bad "$d"; fi
}

# A symlink at the output: the rename replaces the link; its target keeps its bytes.
echo secret >"$work/victim"
ln -s "$work/victim" "$o/out.glb"
accepted "encode onto a symlink at OUT" "$hdmc" encode "$work/plain.gltf" "$o/out.glb"
that "  OUT is a file now, not the symlink" test -f "$o/out.glb" -a ! -L "$o/out.glb"
that "  the symlink's target is unchanged" test "$(cat "$work/victim")" = secret
ln -sf "$work/victim" "$o/out.glb"
accepted "decode a .glb onto a symlink at OUT" "$hdmc" decode "$work/plain.glb" "$o/out.glb"
that "  the symlink's target is unchanged" test "$(cat "$work/victim")" = secret
# A dangling one: its target must not be created.
rm -rf "$work/away" && mkdir "$work/away"
ln -sf "$work/away/made" "$o/out.glb"
accepted "encode onto a dangling symlink at OUT" "$hdmc" encode "$work/plain.gltf" "$o/out.glb"
that "  nothing is created where it pointed" test -z "$(ls -A "$work/away")"
# A FIFO at the output is replaced, never opened (opening it would block).
rm -f "$o/out.glb" && mkfifo "$o/out.glb"
accepted "encode onto a FIFO at OUT" "$hdmc" encode "$work/plain.gltf" "$o/out.glb"
that "  OUT is a file now" test -f "$o/out.glb"
rm -f "$o/out.glb"
(umask 022 && "$hdmc" encode "$work/plain.gltf" "$o/mode.glb" >/dev/null 2>&1)
that "an output gets mode 0666 minus the umask (644 under 022)" \
  test "$(stat -c %a "$o/mode.glb" 2>/dev/null)" = 644
rm -f "$o/mode.glb"

# The old temporary names, OUT.tmp-<pid> and N.obj.tmp-<pid>, planted as symlinks for the next
# few hundred pids: each points at a file of its own in $work/away, which must stay empty.
rm -rf "$work/away" "$o/frames" && mkdir "$work/away" "$o/frames"
# Builtins only from here to the runs, so no pid in the range goes to this script's own forks.
read -r last </proc/sys/kernel/ns_last_pid 2>/dev/null || last=$(sh -c 'echo $$')
names=()
for ((p = last + 1; p <= last + 600; p++)); do
  names+=("$work/away/out.glb.tmp-$p")
  for ((f = 1; f <= frames; f++)); do names+=("$work/away/$f.obj.tmp-$p"); done
done
touch "${names[@]}"
ln -s "$work"/away/out.glb.tmp-* "$o/"
ln -s "$work"/away/*.obj.tmp-* "$o/frames/"
accepted "encode with symlinks planted at OUT.tmp-<pid>" "$hdmc" encode "$work/plain.gltf" "$o/out.glb"
that "  OUT is a file, not a planted symlink" test -f "$o/out.glb" -a ! -L "$o/out.glb"
accepted "decode with symlinks planted at N.obj.tmp-<pid>" "$hdmc" decode "$work/s.hdmc" "$o/frames"
that "  the frames are files, not planted symlinks" \
  test -f "$o/frames/1.obj" -a ! -L "$o/frames/1.obj" -a ! -L "$o/frames/$frames.obj"
that "  nothing was written where the planted symlinks point" \
  test -z "$(find "$work/away" -type f -size +0c)"
rm -rf "$work/away" "$o" && mkdir "$o"

# A failed run leaves no folder it made: a path component longer than NAME_MAX fails after the
# folders above it were made.
long=$(printf 'a%.0s' $(seq 300))
refused "decode into n/<300 characters>/out" "$long" "$o/n" \
  "$hdmc" decode "$work/s.hdmc" "$o/n/$long/out"
refused "sample into n/<300 characters>" "$long" "$o/n" "$hdmc" sample "$o/n/$long" --frames 2
refused "rd --out n/<300 characters>" "$long" "$o/n" \
  "$hdmc" rd "$work/frames" --steps 0.01,0.02 --structures ipp --out "$o/n/$long"
refused "decode a .glb into a missing folder" "$o/n/x.glb" "$o/n" \
  "$hdmc" decode "$work/plain.glb" "$o/n/x.glb"
refused "decode into a path under a file" "plain.glb/out" "" \
  "$hdmc" decode "$work/s.hdmc" "$work/plain.glb/out"

# An output folder that is a symlink is refused: its frames would land where it points.
rm -rf "$work/away" && mkdir "$work/away"
ln -s "$work/away" "$o/link"
refused "decode into a symlink to a folder" "$o/link" "" "$hdmc" decode "$work/s.hdmc" "$o/link"
that "  nothing is written where it points" test -z "$(ls -A "$work/away")"
rm -rf "$work/away" "$o/link"

# An existing folder: an earlier longer run's frames, a file of the user's.
"$hdmc" sample "$o/old" --frames $((frames + 3)) --rings 6 --segments 8 >/dev/null 2>&1
echo mine >"$o/old/notes.txt"
accepted "decode into a folder of a longer earlier run" "$hdmc" decode "$work/s.hdmc" "$o/old"
that "  frames beyond the last are removed, other files kept" \
  test "$(cd "$o/old" && ls | tr '\n' ' ')" = "$(seq 1 "$frames" | sed 's/$/.obj/' | sort | tr '\n' ' ')notes.txt "
"$hdmc" decode "$work/s.hdmc" "$o/fresh" >/dev/null 2>&1
that "  the frames are the decoded ones" diff -r -x notes.txt "$o/old" "$o/fresh"
cp "$work/frames/1.obj" "$o/old/scan.obj"
before=$(ls -lA --time-style=+%s.%N "$o/old")
refused "decode into a folder holding another .obj file" "scan.obj" "" \
  "$hdmc" decode "$work/s.hdmc" "$o/old"
that "  the folder is unchanged" test "$(ls -lA --time-style=+%s.%N "$o/old")" = "$before"
rm -f "$o/old/scan.obj" "$o/old/2.obj" && mkdir "$o/old/2.obj"
before=$(ls -lA --time-style=+%s.%N "$o/old")
refused "decode into a folder holding a folder named 2.obj" "a folder named 2.obj" "" \
  "$hdmc" decode "$work/s.hdmc" "$o/old"
that "  the folder is unchanged" test "$(ls -lA --time-style=+%s.%N "$o/old")" = "$before"
rm -rf "$o" "$work/victim" "$work/s.hdmc"
