# Buffer and image URIs name files inside the glTF file's folder only; FIFOs, devices and
# folders are refused at once; nothing outside the folder is read, named or sized.
mkdir -p "$work/uri/up/in" "$work/uri/secret"
secret="$work/uri/secret/passwd"
printf 'root:x:0:0:the-secret-line:/root:/bin/bash\n' >"$secret"
ln -sf "$secret" "$work/uri/up/in/link.bin"
mkfifo "$work/uri/up/in/fifo.bin"
# uri_case NAME URI [BYTELENGTH]: plain.gltf with a second buffer of that URI and a bufferView
# on it (used by nothing), and an image on that view.
uri_case() {
  python3 - "$work/plain.gltf" "$work/uri/up/in/$1.gltf" "$2" "${3:-44}" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["buffers"].append({"uri": sys.argv[3], "byteLength": int(sys.argv[4])})
j["bufferViews"].append({"buffer": len(j["buffers"]) - 1, "byteLength": int(sys.argv[4])})
json.dump(j, open(sys.argv[2], "w"))
PY
}
uri_case dotdot "../../secret/passwd"
uri_case dotdot-pct "%2e%2e/%2e%2e/secret/passwd"
uri_case absolute "$secret"
uri_case absolute-pct "%2F${secret#/}"
uri_case symlink "link.bin"
uri_case fifo "fifo.bin"
uri_case zero "/dev/zero"
uri_case folder "."
uri_case size-oracle "../../secret/passwd" 1576
uri_case url "file:///etc/passwd"
for c in dotdot dotdot-pct absolute absolute-pct symlink fifo zero folder size-oracle url; do
  f="$work/uri/up/in/$c.gltf"
  for cmd in encode decode info; do
    out="$work/uri/out.glb"
    [ $cmd = info ] && out=""
    if [ $cmd = info ]; then
      refused "$cmd: buffer uri ($c)" "$c.gltf" "" "$hdmc" info "$f"
    else
      refused "$cmd: buffer uri ($c)" "$c.gltf" "$out" "$hdmc" $cmd "$f" "$out"
      no_leak "$cmd: buffer uri ($c) leaks nothing" "$out" "the-secret-line"
    fi
    if grep -qE '44|1576|[^0-9]45[^0-9]|No such|FIFO|folder, not' "$work/err" && [ $c != fifo ] && [ $c != folder ]; then
      bad "$cmd: buffer uri ($c): the message tells about a file outside the folder: $(cat "$work/err")"
    fi
  done
done
# The same rules for an image's URI.
python3 - "$work/plain.gltf" "$work/uri/up/in/image.gltf" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["images"] = [{"uri": "../../secret/passwd"}]
json.dump(j, open(sys.argv[2], "w"))
PY
refused "encode: image uri outside the folder" "image.gltf" "$work/uri/out.glb" \
  "$hdmc" encode "$work/uri/up/in/image.gltf" "$work/uri/out.glb"
no_leak "encode: image uri outside the folder leaks nothing" "$work/uri/out.glb" "the-secret-line"
# A valid external buffer beside the file still works, also through a subfolder and a symlink
# that stays inside.
python3 - "$work/plain.gltf" "$work/uri/up/in" <<'PY'
import base64, json, os, sys
j = json.load(open(sys.argv[1]))
data = base64.b64decode(j["buffers"][0]["uri"].split(",", 1)[1])
os.makedirs(sys.argv[2] + "/sub", exist_ok=True)
open(sys.argv[2] + "/sub/data.bin", "wb").write(data)
os.symlink("sub/data.bin", sys.argv[2] + "/inside-link.bin")
for name, uri in (("external", "sub/data.bin"), ("external-link", "inside-link.bin"),
                  ("external-pct", "sub%2Fdata.bin")):
    j["buffers"][0]["uri"] = uri
    json.dump(j, open(sys.argv[2] + "/" + name + ".gltf", "w"))
PY
for c in external external-link external-pct; do
  accepted "encode: buffer in a file inside the folder ($c)" \
    "$hdmc" encode "$work/uri/up/in/$c.gltf" "$work/uri/ok.glb"
done
# --allow-outside-folder lifts the folder rule, not the others.
cp "$work/uri/up/in/external.gltf" "$work/uri/up/external-above.gltf"
sed -i 's|"sub/data.bin"|"in/sub/data.bin"|' "$work/uri/up/external-above.gltf"
mv "$work/uri/up/external-above.gltf" "$work/uri/up/in/sub/"
sed -i 's|"in/sub/data.bin"|"../../in/sub/data.bin"|' "$work/uri/up/in/sub/external-above.gltf"
refused "info: '..' without --allow-outside-folder" "external-above.gltf" "" \
  "$hdmc" info "$work/uri/up/in/sub/external-above.gltf"
accepted "info: '..' with --allow-outside-folder" \
  "$hdmc" info "$work/uri/up/in/sub/external-above.gltf" --allow-outside-folder
refused "info: a FIFO with --allow-outside-folder" "fifo.gltf" "" \
  "$hdmc" info "$work/uri/up/in/fifo.gltf" --allow-outside-folder
rm -f "$work/uri/ok.glb"
