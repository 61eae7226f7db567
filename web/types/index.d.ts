// Types of dist/hdmc-three.mjs (import from 'hdmc-three'): the decoder and the GLTFLoader
// plugin for EXT_hdmc_morph_compression. Structural types stand in for three.js's, so these
// declarations need no @types/three; GLTFLoader's parser and result fit them.

export { HDMCDecoder, HDMCDecoderAPI, HDMCError, HDMCStreamInfo, HDMCDecodedStream, HDMCStructure, HDMCBytes } from './decoder.js';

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
	/** time spent decoding, milliseconds */
	decodeMs: number;
}

/**
 * GLTFLoader plugin: `loader.register((parser) => new GLTFHDMCExtension(parser))`. Meshes with
 * a compressed primitive get their decoded targets in geometry.morphAttributes.position (and
 * .normal for a NORMAL stream) as relative targets; a bad stream rejects the whole load.
 * Await HDMCDecoder.ready before loading, or let the plugin wait for it.
 */
export declare class GLTFHDMCExtension {
	constructor(parser: HDMCGLTFParser);
	readonly parser: HDMCGLTFParser;
	/** 'EXT_hdmc_morph_compression' */
	readonly name: string;
	/** running totals; copied to gltf.userData.hdmc by afterRoot */
	readonly stats: HDMCLoadStats;
	/** null for a mesh without a compressed primitive (GLTFLoader loads it as usual) */
	loadMesh(meshIndex: number): Promise<any> | null;
	afterRoot(result: { userData: Record<string, any> }): any;
}
