// What EXT_meshopt_compression would save on the buffers of an hdmc .glb that are not HDMC
// streams (issue 16: "a third way" for indices, base attributes and animation data). With the
// default stream-supplied base, the animation samplers' views are the only such buffers; each is
// meshopt-coded as 4-byte elements in ATTRIBUTES mode, as gltfpack would code them.
// usage: node tools/peers/meshopt_gain.mjs FILE.glb ...    (after npm ci in tools/peers)
import fs from 'fs';
import { MeshoptEncoder } from 'meshoptimizer';

await MeshoptEncoder.ready;
for (const file of process.argv.slice(2)) {
  const b = fs.readFileSync(file);
  const jsonLength = b.readUInt32LE(12);
  const gltf = JSON.parse(b.subarray(20, 20 + jsonLength).toString());
  const bin = b.subarray(28 + jsonLength);
  const views = new Set();
  for (const an of gltf.animations || [])
    for (const s of an.samplers)
      for (const index of [s.input, s.output]) {
        const a = gltf.accessors[index];
        if (a.bufferView !== undefined) views.add(a.bufferView);
        if (a.sparse) views.add(a.sparse.indices.bufferView).add(a.sparse.values.bufferView);
      }
  let before = 0, after = 0;
  for (const v of views) {
    const bv = gltf.bufferViews[v];
    const bytes = bin.subarray(bv.byteOffset || 0, (bv.byteOffset || 0) + bv.byteLength);
    const count = Math.floor(bytes.length / 4);
    const coded = MeshoptEncoder.encodeGltfBuffer(new Uint8Array(bytes.subarray(0, count * 4)), count, 4, 'ATTRIBUTES');
    before += bytes.length;
    after += coded.length + bytes.length - count * 4;
  }
  const share = (100 * (before - after) / b.length).toFixed(2);
  console.log(`${file}: ${b.length} bytes; animation views ${before} -> ${after} with meshopt (saves ${before - after}, ${share} % of the file)`);
}
