# Spec-invalid input: streams `decode` refuses are refused by `info` too (for the same reason,
# by the same checks); meshes the glTF 2.0 specification forbids, buffers without a source and
# extension objects of the wrong types are refused before anything is written.
mkdir -p "$work/spec"
"$hdmc" encode "$work/frames" "$work/spec/best.hdmc" >/dev/null 2>&1
"$hdmc" encode "$work/frames" "$work/spec/paper.hdmc" --mode paper >/dev/null 2>&1
# Streams patched per docs/FORMAT.md: the connectivity block (§3: method 3, a raw index >= V, an
# empty payload) with its CRC made good, and a frame payload whose flags byte (§5.4) is 0xff
# under a good packet CRC.
python3 - "$work/spec" <<'PY'
import struct, sys, zlib
out = sys.argv[1]
def varint(n):
    b = b''
    while True:
        if n < 0x80: return b + bytes([n])
        b += bytes([n & 0x7f | 0x80]); n >>= 7
def read_varint(b, i):
    n = s = 0
    while True:
        n |= (b[i] & 0x7f) << s; s += 7; i += 1
        if not b[i - 1] & 0x80: return n, i
for mode in ('best', 'paper'):
    s = open('%s/%s.hdmc' % (out, mode), 'rb').read()
    V, F, T = struct.unpack_from('<III', s, 8)
    size, i = read_varint(s, 40)
    head, block, packets = s[:40], s[i:i + size], s[i + size + 4:]
    def write(name, block, packets=packets):
        open('%s/%s-%s.hdmc' % (out, mode, name), 'wb').write(
            head + varint(len(block)) + block + struct.pack('<I', zlib.crc32(block)) + packets)
    write('method3', bytes([3]) + block[1:])
    raw = [v % V for v in range(3 * T)]
    write('raw', bytes([1]) + struct.pack('<%dI' % len(raw), *raw))
    raw[7] = V
    write('raw-index', bytes([1]) + struct.pack('<%dI' % len(raw), *raw))
    write('empty-block', b'')
    p = 0  # the first packet: type, index, references, size, payload, CRC
    refs = packets[0] >> 4
    _, p = read_varint(packets, 1)
    for _ in range(refs): _, p = read_varint(packets, p)
    n, p = read_varint(packets, p)
    body = packets[:p] + b'\xff' + packets[p + 1:p + n]
    write('payload', block, body + struct.pack('<I', zlib.crc32(body)) + packets[p + n + 4:])
PY
for mode in best paper; do
  accepted "info: $mode stream with raw connectivity" "$hdmc" info "$work/spec/$mode-raw.hdmc"
  for c in method3 raw-index empty-block payload; do
    f="$work/spec/$mode-$c.hdmc"
    refused "decode: $mode stream ($c)" "$mode-$c.hdmc" "$work/spec/out" "$hdmc" decode "$f" "$work/spec/out"
    decode_err=$(cat "$work/err")
    refused "info: $mode stream ($c)" "$mode-$c.hdmc" "" "$hdmc" info "$f"
    [ "$(sed 's/^hdmc info/hdmc decode/' "$work/err")" = "$decode_err" ] ||
      bad "info: $mode stream ($c): not decode's reason: $(cat "$work/err") / $decode_err"
    refused "info --json: $mode stream ($c)" "$mode-$c.hdmc" "" "$hdmc" info "$f" --json
  done
done
# The same inside glTF: a stream's last frame payload and its connectivity block (which a
# paper-mode stream's frames never read), in the default output and in --draco-base --mode paper.
"$hdmc" encode "$work/plain.gltf" "$work/spec/best.glb" >/dev/null 2>&1
"$hdmc" encode "$work/plain.gltf" "$work/spec/paper.glb" --draco-base --mode paper >/dev/null 2>&1
python3 - "$work/spec" <<'PY'
import json, struct, sys, zlib
out = sys.argv[1]
def read_varint(b, i):
    n = s = 0
    while True:
        n |= (b[i] & 0x7f) << s; s += 7; i += 1
        if not b[i - 1] & 0x80: return n, i
for mode in ('best', 'paper'):
    glb = bytearray(open('%s/%s.glb' % (out, mode), 'rb').read())
    n = struct.unpack_from('<I', glb, 12)[0]
    j = json.loads(glb[20:20 + n])
    bv = j['bufferViews'][j['meshes'][0]['primitives'][0]['extensions']
                          ['EXT_hdmc_morph_compression']['bufferView']]
    at = 20 + n + 8 + bv.get('byteOffset', 0)
    s = glb[at:at + bv['byteLength']]
    size, i = read_varint(s, 40)
    def write(name, s):
        g = bytearray(glb); g[at:at + len(s)] = s
        open('%s/%s-%s.glb' % (out, mode, name), 'wb').write(g)
    c = bytearray(s); c[i] = 3
    c[i + size:i + size + 4] = struct.pack('<I', zlib.crc32(bytes(c[i:i + size])))
    write('method3', c)
    p = i + size + 4
    while True:  # to the last packet
        start, refs = p, s[p] >> 4
        _, p = read_varint(s, p + 1)
        for _ in range(refs): _, p = read_varint(s, p)
        length, p = read_varint(s, p)
        if p + length + 4 == len(s): break
        p += length + 4
    c = bytearray(s); c[p] = 0xff
    c[p + length:p + length + 4] = struct.pack('<I', zlib.crc32(bytes(c[start:p + length])))
    write('payload', c)
PY
for mode in best paper; do
  for c in method3 payload; do
    f="$work/spec/$mode-$c.glb"
    refused "decode: glTF, $mode stream ($c)" "$mode-$c.glb" "$work/spec/out.glb" "$hdmc" decode "$f" "$work/spec/out.glb"
    refused "info: glTF, $mode stream ($c)" "$mode-$c.glb" "" "$hdmc" info "$f"
  done
done
# Meshes the glTF 2.0 specification forbids (the Khronos validator reports each as an error):
# refused by every command, in a plain file and in a compressed one.
"$hdmc" encode "$work/plain.gltf" "$work/spec/compressed.gltf" >/dev/null 2>&1
python3 - "$work/plain.gltf" "$work/spec/compressed.gltf" "$work/spec" <<'PY'
import copy, json, sys
plain, compressed, out = sys.argv[1:4]
def write(src, name, mutate):
    j = json.load(open(src))
    mutate(j)
    json.dump(j, open('%s/%s.gltf' % (out, name), 'w'))
def second_primitive(targets):
    def mutate(j):
        p = copy.deepcopy(j['meshes'][0]['primitives'][0])
        p.pop('extensions', None)
        p['targets'] = p['targets'][:targets]
        if not targets: del p['targets']
        j['meshes'][0]['primitives'].append(p)
    return mutate
def normal_target(j):
    j['meshes'][0]['primitives'][0]['targets'][0]['NORMAL'] = j['meshes'][0]['primitives'][0]['targets'][0]['POSITION']
for src, tag in ((plain, 'plain'), (compressed, 'compressed')):
    write(src, tag + '-unequal-targets', second_primitive(3))
    write(src, tag + '-no-targets-beside', second_primitive(0))
    write(src, tag + '-mesh-weights', lambda j: j['meshes'][0].update(weights=[0, 0, 0]))
    write(src, tag + '-node-weights', lambda j: j['nodes'][0].update(weights=[1] * 7))
    write(src, tag + '-normal-target', normal_target)
    write(src, tag + '-weights-ok', lambda j: j['meshes'][0].update(weights=[0] * 5))
write(plain, 'plain-same-targets', second_primitive(5))
PY
for tag in plain compressed; do
  for c in unequal-targets no-targets-beside mesh-weights node-weights normal-target; do
    f="$work/spec/$tag-$c.gltf"
    refused "info: $tag $c" "$tag-$c.gltf" "" "$hdmc" info "$f"
    refused "encode: $tag $c" "$tag-$c.gltf" "$work/spec/out.glb" "$hdmc" encode "$f" "$work/spec/out.glb"
    refused "decode: $tag $c" "$tag-$c.gltf" "$work/spec/out.glb" "$hdmc" decode "$f" "$work/spec/out.glb"
  done
  accepted "encode: $tag, one weight per target" "$hdmc" encode "$work/spec/$tag-weights-ok.gltf" "$work/spec/ok.glb"
done
m=$("$hdmc" info "$work/spec/plain-mesh-weights.gltf" 2>&1)
case $m in
*"meshes[0].weights: 3 weights for 5 morph targets"*) ok "info: mesh weights: the message names the object and both counts" ;;
*) bad "info: mesh weights: the message does not name the object and both counts: $m" ;;
esac
accepted "encode: two primitives with 5 targets each" "$hdmc" encode "$work/spec/plain-same-targets.gltf" "$work/spec/ok.glb"
rm -f "$work/spec/ok.glb"
# Buffers without a uri: only a GLB's buffers[0] can be its BIN chunk (tinygltf copied the chunk
# for every other one: 2 500 of them cost the chunk's size 2 500 times), and an
# EXT_meshopt_compression fallback has no bytes at all.
python3 - "$work/plain.glb" "$work/plain.gltf" "$work/spec" <<'PY'
import json, struct, sys
glb, gltf, out = sys.argv[1:4]
b = open(glb, 'rb').read()
n = struct.unpack_from('<I', b, 12)[0]
j = json.loads(b[20:20 + n])
size = struct.unpack_from('<I', b, 20 + n)[0]
bin_ = b[20 + n + 8:20 + n + 8 + size]
def write(name, j):
    t = json.dumps(j).encode()
    t += b' ' * (-len(t) % 4)
    body = struct.pack('<II', len(t), 0x4E4F534A) + t + struct.pack('<II', len(bin_), 0x004E4942) + bin_
    open('%s/%s.glb' % (out, name), 'wb').write(struct.pack('<III', 0x46546C67, 2, 12 + len(body)) + body)
def variant(mutate):
    k = json.loads(json.dumps(j)); mutate(k); return k
# 2 500 buffers on a BIN chunk padded to 400 KB: a 460 KB file that cost about 1 GB.
plain_bin = bin_
bin_ = bin_ + bytes(400000 - len(bin_))
write('uriless-many', variant(lambda k: k['buffers'].extend({'byteLength': len(bin_)} for _ in range(2500))))
bin_ = plain_bin
def used(k):
    k['buffers'].append({'byteLength': len(bin_)})
    k['bufferViews'].append({'buffer': 1, 'byteLength': 16})
    k['images'] = [{'bufferView': len(k['bufferViews']) - 1, 'mimeType': 'image/png'}]
write('uriless-used', variant(used))
def fallback(k):
    k['buffers'].append({'byteLength': 64, 'extensions': {'EXT_meshopt_compression': {'fallback': True}}})
    k['extensionsUsed'] = k.get('extensionsUsed', []) + ['EXT_meshopt_compression']
write('uriless-fallback', variant(fallback))
def not_fallback(k):
    fallback(k)
    k['buffers'][-1]['extensions']['EXT_meshopt_compression']['fallback'] = 'true'
write('uriless-not-fallback', variant(not_fallback))
t = json.load(open(gltf))
t['buffers'].append({'byteLength': 16})
json.dump(t, open(out + '/uriless.gltf', 'w'))
PY
for c in uriless-many.glb uriless-used.glb uriless-not-fallback.glb uriless.gltf; do
  refused "info: buffer without uri ($c)" "$c" "" "$hdmc" info "$work/spec/$c"
  refused "encode: buffer without uri ($c)" "$c" "$work/spec/out.glb" "$hdmc" encode "$work/spec/$c" "$work/spec/out.glb"
  refused "decode: buffer without uri ($c)" "$c" "$work/spec/out.glb" "$hdmc" decode "$work/spec/$c" "$work/spec/out.glb"
done
accepted "info: an EXT_meshopt_compression fallback buffer without uri" "$hdmc" info "$work/spec/uriless-fallback.glb"
accepted "encode: an EXT_meshopt_compression fallback buffer without uri" \
  "$hdmc" encode "$work/spec/uriless-fallback.glb" "$work/spec/ok.glb"
rm -f "$work/spec/ok.glb"
# Every member of the EXT_hdmc_morph_compression object with its schema's type (tinygltf drops
# a null member: "base": null read as false, and the stream's base went unused).
"$hdmc" encode "$work/plain.gltf" "$work/spec/ext.gltf" --coarse-base >/dev/null 2>&1
python3 - "$work/spec/ext.gltf" "$work/spec" <<'PY'
import json, sys
src, out = sys.argv[1:3]
cases = {
    'base-null': ('base', None), 'base-number': ('base', 1), 'base-string': ('base', 'true'),
    'bufferView-string': ('bufferView', '0'), 'bufferView-null': ('bufferView', None),
    'bufferView-fraction': ('bufferView', 0.5), 'attributes-array': ('attributes', [0]),
    'attributes-null': ('attributes', None), 'attribute-string': ('attributes', {'NORMAL': '0'}),
    'attribute-key': ('attributes', {'COLOR_0': 0}), 'extensions-null': ('extensions', None),
    'extensions-array': ('extensions', []), 'object-null': (None, None), 'object-array': (None, [0]),
    'extras-ok': ('extras', None), 'extensions-ok': ('extensions', {}),
}
for name, (key, value) in cases.items():
    j = json.load(open(src))
    ext = j['meshes'][0]['primitives'][0]['extensions']
    assert ext['EXT_hdmc_morph_compression']['base'] is True
    if key is None:
        ext['EXT_hdmc_morph_compression'] = value
    else:
        ext['EXT_hdmc_morph_compression'][key] = value
    json.dump(j, open('%s/ext-%s.gltf' % (out, name), 'w'))
PY
for c in base-null base-number base-string bufferView-string bufferView-null bufferView-fraction \
  attributes-array attributes-null attribute-string attribute-key extensions-null extensions-array \
  object-null object-array; do
  f="$work/spec/ext-$c.gltf"
  refused "info: extension member of the wrong type ($c)" "ext-$c.gltf" "" "$hdmc" info "$f"
  refused "decode: extension member of the wrong type ($c)" "ext-$c.gltf" "$work/spec/out.glb" "$hdmc" decode "$f" "$work/spec/out.glb"
done
for c in extras-ok extensions-ok; do
  accepted "decode: extension with $c" "$hdmc" decode "$work/spec/ext-$c.gltf" "$work/spec/ok.glb"
done
rm -f "$work/spec/ok.glb"
