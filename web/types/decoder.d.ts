// Types of dist/hdmc-decoder.mjs (import from 'hdmc-three/decoder'): the libhdmc decoder in
// WebAssembly, without three.js. Every member but `ready` and `supported` throws until `ready`
// has resolved. Hand-written; web/test/pack_check.sh type-checks a consumer against them.

/** Prediction structure of a stream (hdmc_structure); a number for a value this build does not name. */
export type HDMCStructure = 'ipp' | 'ibp' | 'ltr' | 'hmocc' | 'base';

/** Anything that holds the bytes of a stream. */
export type HDMCBytes = ArrayBufferView | ArrayBufferLike;

/** The stream header (hdmc_stream_info in lib/hdmc.h). */
export interface HDMCStreamInfo {
	/** bitstream version (1 to 4) */
	version: number;
	/** coding mode: 0 paper, 1 best (hdmc_mode) */
	mode: number;
	structure: HDMCStructure | number;
	/** V */
	vertexCount: number;
	/** F */
	frameCount: number;
	/** T (0 in glTF files: the triangles are the primitive's) */
	triangleCount: number;
	/** quantizer step size */
	step: number;
	bFrames: number;
	ltrPeriod: number;
	/** 0 zero order, 1 first order (hdmc_predictor) */
	predictor: number;
	/** hdmc_k_source */
	kSource: number;
	/** hdmc_bipred */
	bipred: number;
	separateRemainderModel: boolean;
	headerBytes: number;
	connectivityBytes: number;
	totalBytes: number;
}

/** What decodeFrames returns for a raw .hdmc stream. */
export interface HDMCDecodedStream {
	info: HDMCStreamInfo;
	/** frameCount arrays of vertexCount * 3 absolute positions */
	frames: Float32Array[];
	/** triangleCount * 3 vertex indices (the stream's own connectivity; empty in glTF files) */
	indices: Uint32Array;
}

/** A decode error: bad data, or counts that do not match the caller's. */
export declare class HDMCError extends Error {
	constructor(message: string, code?: number);
	name: 'HDMCError';
	/** the library's negative hdmc_result (-4 bad magic, -6 truncated, -8 checksum, ...), or
	 * undefined for a count mismatch */
	code: number | undefined;
}

export interface HDMCDecoderAPI {
	/** Resolves once the wasm module (hdmc.wasm, next to the module) is compiled. */
	ready: Promise<void>;
	/** Whether this engine has WebAssembly. */
	supported: boolean;
	/** Reads and checks the header and packet framing without decoding frames. */
	readInfo(stream: HDMCBytes): HDMCStreamInfo;
	/**
	 * Decodes one EXT_hdmc_morph_compression stream into morph targets: frameCount - 1 arrays,
	 * target i = decoded frame i + 1 - base (float32), i.e. three.js relative targets.
	 * @param base the primitive's POSITION (or NORMAL), vertexCount * 3 values
	 * @param targetCount the primitive's target count; a stream of another frame count, or of
	 * another vertex count than base, throws
	 */
	decodeMorphTargets(stream: HDMCBytes, base: Float32Array | ArrayLike<number>, targetCount?: number): Float32Array[];
	/** The base a stream supplies ("base": true): frame 0 and the stream's triangles. */
	decodeBase(stream: HDMCBytes): { positions: Float32Array; indices: Uint32Array };
	/** Decodes every frame of a stream, and its connectivity. */
	decodeFrames(stream: HDMCBytes): HDMCDecodedStream;
	/**
	 * Decodes the stream's triangles (triangleCount * 3 indices).
	 * @param triangleCount the header's count, read from the stream when omitted
	 */
	decodeConnectivity(stream: HDMCBytes, triangleCount?: number): Uint32Array;
}

export declare const HDMCDecoder: HDMCDecoderAPI;
