// Types of dist/hdmc-three.mjs (import from 'hdmc-three'): the decoder and the GLTFLoader
// plugin for EXT_hdmc_morph_compression. Structural types stand in for three.js's, so these
// declarations need no @types/three; GLTFLoader's parser and result fit them.

export { HDMCDecoder, HDMCDecoderAPI, HDMCError, HDMCStreamInfo, HDMCDecodedStream, HDMCStructure, HDMCBytes, HDMCStreamDecoder, HDMCFrameInfo } from './decoder.js';
import type { HDMCBytes, HDMCStreamInfo } from './decoder.js';

/** What the plugin uses of GLTFLoader's GLTFParser. */
export interface HDMCGLTFParser {
	json: any;
	associations: Map<any, any>;
	getDependency(type: string, index: number): Promise<any>;
	loadMesh(meshIndex: number): Promise<any>;
}

/** gltf.userData.hdmc after a load: what the plugin decoded. */
export interface HDMCLoadStats {
	/** compressed primitives decoded */
	primitives: number;
	/** POSITION targets replaced by decoded ones */
	targets: number;
	/** bytes of every stream decoded (POSITION and NORMAL) */
	streamBytes: number;
	/** time spent decoding on the loading thread, milliseconds (streamed primitives: the base only) */
	decodeMs: number;
	/** primitives played by an HDMCMeshCache (gltf.userData.hdmcMeshCaches) instead of expanded */
	streamed: number;
}

/** A Worker running hdmc-worker.mjs (structural, so no DOM lib is needed). */
export interface HDMCWorkerLike {
	postMessage(message: any, transfer?: any[]): void;
	addEventListener(type: 'message', listener: (event: { data: any }) => void): void;
}

/** GLTFHDMCExtension's options. */
export interface HDMCExtensionOptions {
	/**
	 * 'auto' (default): stream a primitive whose expanded targets (targets x vertices x 12 bytes,
	 * twice with a NORMAL stream) exceed streamingThreshold; true: stream every primitive that can
	 * be (float POSITION targets, NORMAL targets only with a NORMAL stream); false: expand all.
	 */
	streaming?: 'auto' | boolean;
	/** bytes, default 64 MiB */
	streamingThreshold?: number;
	/** HDMCMeshCache's worker option, default true */
	worker?: boolean | HDMCWorkerLike;
	/** further HDMCMeshCache options (slots, prefetch, seekDecoders, onDecode) */
	meshCache?: Partial<HDMCMeshCacheOptions>;
}

/** What an HDMCMeshCache has done so far. */
export interface HDMCMeshCacheStats {
	/** update() calls */
	updates: number;
	/** of which the geometry showed the influences read */
	current: number;
	/** of which a target was still being decoded (the last complete frame stayed) */
	stale: number;
	/** targets the worker decoded */
	decoded: number;
	/** the worker's time for them, milliseconds */
	decodeMs: number;
	maxDecodeMs: number;
	/** decodes that did not follow the previous one (a seek through a reference chain) */
	seeks: number;
	/** bound on the worker decoder's wasm memory for this stream */
	wasmBytes: number;
	/** bytes of the cache's own buffers (base, shown, slots; POSITION and NORMAL) */
	bufferBytes: number;
	/** the worker's wasm memory, as last reported */
	workerHeapBytes: number;
}

export interface HDMCMeshCacheOptions {
	/** the POSITION stream */
	stream: HDMCBytes;
	/** the NORMAL stream, optional */
	normalStream?: HDMCBytes;
	/** the glTF base the targets are relative to (default: the geometry's position attribute) */
	base?: ArrayLike<number>;
	/** what the POSITION stream's targets are decoded against when not base (a delta stream's frame 0) */
	reference?: ArrayLike<number>;
	baseNormal?: ArrayLike<number>;
	/** initial influences when the mesh has none of the right length */
	influences?: ArrayLike<number>;
	/** true (default): the shared module worker; false: decode on this thread (still asynchronous); or a Worker running hdmc-worker.mjs */
	worker?: boolean | HDMCWorkerLike;
	/** decoded targets kept per attribute, default 8 */
	slots?: number;
	/** targets decoded ahead at least, default 1 */
	prefetch?: number;
	/** decoders per stream in the worker, default 1; more are parked F / seekDecoders frames apart in idle time to shorten seeks (each O(V) memory) */
	seekDecoders?: number;
	onDecode?: (event: { target: number; ms: number; seek: boolean }) => void;
}

/**
 * Streaming playback of a mesh cache: one position (and normal) buffer, targets decoded on demand
 * in a Web Worker. Each update() shows base + sum of influence x target over the mesh's non-zero
 * morphTargetInfluences (binary64, stored as float32), once those targets are decoded.
 */
export declare class HDMCMeshCache {
	/** the cache playing a mesh, if any */
	static of(mesh: any): HDMCMeshCache | undefined;
	/** update() on every cache under root; returns how many show their current influences */
	static updateAll(root: { traverse(callback: (object: any) => void): void }): number;
	constructor(mesh: any, options: HDMCMeshCacheOptions);
	readonly mesh: any;
	/** resolves once the worker has opened (and checked) the streams; rejects on a bad stream */
	readonly ready: Promise<HDMCMeshCache>;
	/** the POSITION stream's header, once ready */
	readonly info: HDMCStreamInfo | null;
	readonly targetCount: number;
	readonly stats: HDMCMeshCacheStats;
	/** the error that stopped the cache, if any */
	readonly error: Error | null;
	/** reads mesh.morphTargetInfluences; true when the geometry shows them (else requested, last frame kept) */
	update(): boolean;
	/** resolves once the geometry shows the influences of the last update() */
	current(): Promise<HDMCMeshCache>;
	/** stops decoding (the worker closes the streams); the geometry keeps the last frame */
	dispose(): void;
}

/**
 * GLTFLoader plugin: `loader.register((parser) => new GLTFHDMCExtension(parser, options))`. Meshes
 * with a compressed primitive get their decoded targets in geometry.morphAttributes.position (and
 * .normal for a NORMAL stream) as relative targets, or, when streamed (options.streaming), an
 * HDMCMeshCache; a bad stream rejects the whole load.
 * Await HDMCDecoder.ready before loading, or let the plugin wait for it.
 */
export declare class GLTFHDMCExtension {
	constructor(parser: HDMCGLTFParser, options?: HDMCExtensionOptions);
	readonly options: Required<Omit<HDMCExtensionOptions, 'meshCache'>> & { meshCache: Partial<HDMCMeshCacheOptions> };
	/** the caches of streamed primitives; also gltf.userData.hdmcMeshCaches after the load */
	readonly meshCaches: HDMCMeshCache[];
	readonly parser: HDMCGLTFParser;
	/** 'EXT_hdmc_morph_compression' */
	readonly name: string;
	/** running totals; copied to gltf.userData.hdmc by afterRoot */
	readonly stats: HDMCLoadStats;
	/** null for a mesh without a compressed primitive (GLTFLoader loads it as usual) */
	/** takes the targets of the primitives it will stream out of parser.json until afterRoot */
	beforeRoot(): null;
	loadMesh(meshIndex: number): Promise<any> | null;
	afterRoot(result: { userData: Record<string, any> }): any;
}
