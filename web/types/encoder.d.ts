// Types of dist/hdmc-encoder.mjs (import from 'hdmc-three/encoder'): the libhdmc encoder in
// WebAssembly; its streams are byte for byte what `hdmc encode` writes for the same frames and
// options. Every member but `ready` and `defaultStep` throws until `ready` has resolved.

import type { HDMCStructure } from './decoder.js';

/** Encoder options, named as the CLI's; omitted ones take the library's defaults (step: the CLI's). */
export interface HDMCEncodeOptions {
	/** quantizer step, > 0, in position units (default: HDMCEncoder.defaultStep of the frames) */
	step?: number;
	structure?: HDMCStructure | number;
	mode?: 'best' | 'paper' | number;
	/** IBP: B frames between anchors, >= 1 */
	bFrames?: number;
	/** LTR: distance between LTR frames, >= 1 */
	ltrPeriod?: number;
	predictor?: 'zero' | 'first' | number;
	kSource?: 'values' | 'indices' | number;
	bipred?: 'average' | 'distance' | number;
	separateRemainder?: boolean | number;
	/** best mode: B frames at step * 2^(bStepCode / 4), <= 63 */
	bStepCode?: number;
	/** best mode: rounding offset of the quantizer, in [0, 0.5] */
	deadzone?: number;
	/** paper mode: 0 (version 4) or 1 */
	paperVersion?: number;
	/** best-mode tool bits (1 traversal, 2 contexts, 4 parallelograms) */
	bestTools?: number;
	/** false switches the tool off (as --no-traversal) */
	traversal?: boolean;
	contexts?: boolean;
	parallelograms?: boolean;
	/** also return what a decoder will output */
	reconstruction?: boolean;
}

/** The library's defaults (hdmc_encode_options_default), enums as names. */
export interface HDMCEncodeDefaults {
	step: number;
	structure: HDMCStructure;
	mode: 'best' | 'paper';
	bFrames: number;
	ltrPeriod: number;
	predictor: 'zero' | 'first';
	kSource: 'values' | 'indices';
	bipred: 'average' | 'distance';
	separateRemainder: boolean;
	bestTools: number;
	bStepCode: number;
	deadzone: number;
	paperVersion: number;
}

export interface HDMCEncodeResult {
	stream: Uint8Array;
	/** the step used */
	step: number;
	/** frameCount * vertexCount * 3 floats, when options.reconstruction */
	reconstruction?: Float32Array;
}

/** Frames: frame-major floats (frameCount * vertexCount * 3), or one array of vertexCount * 3 per frame. */
export type HDMCFrames = Float32Array | ArrayLike<number> | ArrayLike<number>[];

/** Bad arguments or options; code is the library's negative hdmc_result (-1 invalid argument). */
export declare class HDMCError extends Error {
	constructor(message: string, code?: number);
	name: 'HDMCError';
	code: number | undefined;
}

export interface HDMCEncoderAPI {
	/** Resolves once the wasm module is compiled. */
	ready: Promise<void>;
	defaults(): HDMCEncodeDefaults;
	/** The CLI's default step: bounding-box diagonal of all frames / 1000 (1e-3 for a point). */
	defaultStep(frames: HDMCFrames, vertexCount: number): number;
	/**
	 * Encodes a dynamic mesh into one HDMC stream (hdmc_encode).
	 * @param indices triangle list, 3T vertex indices (empty for none)
	 */
	encode(frames: HDMCFrames, vertexCount: number, indices?: Uint32Array | ArrayLike<number>, options?: HDMCEncodeOptions): HDMCEncodeResult;
	/** The built-in sample, as `hdmc sample` writes it (defaults 48 rings, 64 segments, 120 frames). */
	sample(rings?: number, segments?: number, frames?: number): { positions: Float32Array; indices: Uint32Array; vertexCount: number };
}

export declare const HDMCEncoder: HDMCEncoderAPI;
