# Nothing an input names can make hdmc wait: FIFOs, devices and folders are refused at once,
# wherever they appear (an OBJ frame, the input itself, a buffer URI beside a glTF file).
mkdir -p "$work/hang/fifo-frame" "$work/hang/zero-frame" "$work/hang/dir-frame"
for d in fifo-frame zero-frame; do cp "$work/frames"/*.obj "$work/hang/$d/"; done
rm "$work/hang/fifo-frame/2.obj" "$work/hang/zero-frame/2.obj"
mkfifo "$work/hang/fifo-frame/2.obj"
ln -s /dev/zero "$work/hang/zero-frame/2.obj"
refused "encode: an OBJ frame that is a FIFO" "fifo-frame/2.obj" "$work/hang/o.hdmc" \
  "$hdmc" encode "$work/hang/fifo-frame" "$work/hang/o.hdmc"
refused "encode: an OBJ frame that is a symlink to /dev/zero" "zero-frame/2.obj" "$work/hang/o.hdmc" \
  "$hdmc" encode "$work/hang/zero-frame" "$work/hang/o.hdmc"
refused "eval: an OBJ frame that is a FIFO" "fifo-frame/2.obj" "" \
  "$hdmc" eval "$work/frames" "$work/hang/fifo-frame"
mkfifo "$work/hang/in.glb" "$work/hang/in.hdmc"
ln -s /dev/zero "$work/hang/zero.glb"
ln -s /dev/zero "$work/hang/zero.hdmc"
for f in in.glb zero.glb; do
  refused "info: the glTF input is $f" "$f" "" "$hdmc" info "$work/hang/$f"
  refused "encode: the glTF input is $f" "$f" "$work/hang/o.glb" "$hdmc" encode "$work/hang/$f" "$work/hang/o.glb"
  refused "decode: the glTF input is $f" "$f" "$work/hang/o.glb" "$hdmc" decode "$work/hang/$f" "$work/hang/o.glb"
done
for f in in.hdmc zero.hdmc; do
  refused "info: the stream is $f" "$f" "" "$hdmc" info "$work/hang/$f"
  refused "decode: the stream is $f" "$f" "$work/hang/out" "$hdmc" decode "$work/hang/$f" "$work/hang/out"
done
