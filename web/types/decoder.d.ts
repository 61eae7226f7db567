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

/** What HDMCStreamDecoder.frameInfo returns (hdmc_decoder_frame_info). */
export interface HDMCFrameInfo {
	type: 'I' | 'P' | 'B' | 'LTR' | 'STR' | number;
	/** position of the frame's packet in the stream */
	codingOrder: number;
	/** display indices of its references (0, 1 or 2) */
	references: number[];
	payloadBytes: number;
}

/**
 * One stream kept open for random access (HDMCDecoder.openStream). The next frame costs one
 * frame's decode; any other frame is decoded through its reference chain. Call close() when done.
 */
export interface HDMCStreamDecoder {
	readonly info: HDMCStreamInfo;
	readonly streamBytes: number;
	/** upper bound of this decoder's wasm memory: the library's (hdmc_decoder_memory) + the stream, frame and base copies */
	readonly wasmBytes: number;
	/** absolute positions of a frame (vertexCount * 3), into out when given; throws on a frame outside the stream */
	decodeFrame(frame: number, out?: Float32Array): Float32Array;
	/** glTF morph target t = frame t + 1 - base (float32); needs openStream's base */
	decodeTarget(target: number, out?: Float32Array): Float32Array;
	frameInfo(frame: number): HDMCFrameInfo;
	/** frees the decoder's wasm memory; later calls throw; safe to call twice */
	close(): void;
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
	 * @param base the primitive's POSITION (or NORMAL), vertexCount * 3 values; null for a delta
	 * stream ("delta": true), whose targets are relative to its own decoded frame 0
	 * @param targetCount the primitive's target count; a stream of another frame count, or of
	 * another vertex count than base, throws
	 */
	decodeMorphTargets(stream: HDMCBytes, base: Float32Array | ArrayLike<number> | null, targetCount?: number): Float32Array[];
	/** Frame 0 of a stream, vertexCount * 3 values: what a delta stream's targets are relative to. */
	decodeFirstFrame(stream: HDMCBytes): Float32Array;
	/** The base a stream supplies ("base": true): frame 0 and the stream's triangles. */
	decodeBase(stream: HDMCBytes): { positions: Float32Array; indices: Uint32Array };
	/** Decodes every frame of a stream, and its connectivity. */
	decodeFrames(stream: HDMCBytes): HDMCDecodedStream;
	/**
	 * Decodes the stream's triangles (triangleCount * 3 indices).
	 * @param triangleCount the header's count, read from the stream when omitted
	 */
	decodeConnectivity(stream: HDMCBytes, triangleCount?: number): Uint32Array;
	/**
	 * Opens a stream for random access, one frame per call, until close().
	 * @param base the glTF base decodeTarget subtracts (vertexCount * 3 values), optional
	 */
	openStream(stream: HDMCBytes, base?: Float32Array | ArrayLike<number>): HDMCStreamDecoder;
	/** bytes of this module's wasm memory (it only grows) */
	memoryBytes(): number;
}

export declare const HDMCDecoder: HDMCDecoderAPI;
