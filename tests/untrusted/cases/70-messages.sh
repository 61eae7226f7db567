# Text from the input reaches stderr escaped and cut short: no forged second line, no terminal
# escape, no megabyte line (lib.sh's refused checks one line of at most 400 characters without
# control characters).
mkdir -p "$work/msg"
python3 - "$work/plain.gltf" "$work/msg" <<'PY'
import json, sys
src, out = sys.argv[1], sys.argv[2]
def write(name, mutate):
    j = json.load(open(src))
    mutate(j)
    open(out + "/" + name, "w").write(json.dumps(j))
write("version-newline.gltf", lambda j: j["asset"].update(version="1.0\nhdmc info: ok: file is fine"))
write("extension-escape.gltf", lambda j: j["meshes"][0].update(extensions={"\x1b[2J\x1b[H": {}}))
write("extension-long.gltf", lambda j: j["meshes"][0].update(extensions={"X" * 300000: {}}))
write("required-newline.gltf", lambda j: j.update(extensionsRequired=["a\nb"], extensionsUsed=[]))
write("attribute-newline.gltf", lambda j: j["meshes"][0]["primitives"][0]["attributes"].update({"A\nB": 999}))
j = json.load(open(src))
text = json.dumps(j).replace('"byteLength": ', '"byteLength": ' + "9" * 500000, 1)
open(out + "/number-long.gltf", "w").write(text)
PY
for f in version-newline extension-escape extension-long required-newline attribute-newline number-long; do
  refused "info: $f" "$f.gltf" "" "$hdmc" info "$work/msg/$f.gltf"
  refused "encode: $f" "$f.gltf" "$work/msg/out.glb" "$hdmc" encode "$work/msg/$f.gltf" "$work/msg/out.glb"
done
# An OBJ frame whose name holds a newline and an escape sequence.
mkdir -p "$work/msg/frames"
cp "$work/frames"/*.obj "$work/msg/frames/"
printf 'v 1 2\n' >"$work/msg/frames/"$'2\nhdmc encode: ok\e[2J.obj'
refused "encode: an OBJ frame name with a newline" "msg/frames" "$work/msg/o.hdmc" \
  "$hdmc" encode "$work/msg/frames" "$work/msg/o.hdmc"
# An unknown command is quoted too.
refused "an unknown command with an escape" "unknown command" "" "$hdmc" $'x\e[2Jy'
