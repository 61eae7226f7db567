# The inputs every case builds on are valid: each command accepts them.
accepted "encode plain.gltf" "$hdmc" encode "$work/plain.gltf" "$work/s.glb"
accepted "info plain.glb" "$hdmc" info "$work/plain.glb"
rm -f "$work/s.glb"
