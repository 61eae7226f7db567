// Types of dist/hdmc-gltf-transform.mjs (import from 'hdmc-three/gltf-transform'): the glTF
// Transform extension for EXT_hdmc_morph_compression and the hdmc() transform. Needs
// @gltf-transform/core's own types (the package's peer dependency). Reading and writing throw
// until `ready` has resolved.

import type { Extension, ExtensionProperty, PropertyType, ReaderContext, Transform, WriterContext } from '@gltf-transform/core';
import type { HDMCEncodeOptions } from './encoder.js';
import type { HDMCStructure } from './decoder.js';

/** Resolves once the WASM decoder and encoder are loaded. */
export declare const ready: Promise<void>;

/**
 * Options of hdmc(), named as the CLI's; omitted ones take its defaults. The codec options of
 * HDMCEncodeOptions (mode, bFrames, deadzone, traversal, ...) pass through to the encoder.
 */
export interface HDMCTransformOptions extends Omit<HDMCEncodeOptions, 'step' | 'structure' | 'reconstruction'> {
	/** quantizer step, > 0 (default: per mesh, bounding-box diagonal of all frames / 1000); not with rms */
	step?: number;
	/** instead of step: the largest step whose RMS over the target frames is <= rms, one for every primitive */
	rms?: number;
	/** default: all five, the smallest kept */
	structure?: HDMCStructure;
	/** 'auto' (default): the base from the stream for every indexed primitive whose POSITION and indices no other primitive uses, without KHR_draco_mesh_compression (the CLI's policy) */
	base?: 'auto' | 'stream' | 'plain';
	/** EXTMeshoptCompression (@gltf-transform/extensions): added to the document so that a stream-base primitive's other attributes are coded with it, as the CLI does; false or omitted: not added */
	meshopt?: (new (...args: any[]) => Extension) & { EXTENSION_NAME: string } | false;
	/** NORMAL / TANGENT targets: 'compress' (default, as streams), 'keep' as accessors, 'drop' */
	normals?: 'compress' | 'keep' | 'drop';
	/** step of the NORMAL / TANGENT streams in unit-normal units (default 1/128) */
	normalStep?: number;
	/** rewrite dense `weights` animation outputs as sparse when smaller (default true) */
	sparseWeights?: boolean;
}

/** The streams a primitive was read with (shared, not copied, by clone()). */
export interface HDMCSource {
	readonly stream: Uint8Array;
	readonly attributes: { NORMAL?: Uint8Array; TANGENT?: Uint8Array };
	/** the stream supplied the base ("base": true) */
	readonly base: boolean;
	/** its targets are relative to its own frame 0 ("delta": true) */
	readonly delta: boolean;
	/** the settings read from the streams, as hdmc() options */
	readonly options: HDMCTransformOptions;
	/** of the base, indices, NORMAL / TANGENT and targets the streams decoded to */
	readonly fingerprint: string;
	readonly vertexHashes: Uint32Array | null;
}

/**
 * Attached by hdmc() to each primitive it marks, and by reading to each primitive read from a
 * stream: the options it is encoded with on write, and for a read one its source streams, written
 * again unchanged while the primitive and the options are.
 */
export declare class HDMCPrimitiveSettings extends ExtensionProperty {
	static EXTENSION_NAME: string;
	readonly extensionName: string;
	readonly propertyType: string;
	readonly parentTypes: string[];
	protected init(): void;
	getOptions(): HDMCTransformOptions;
	setOptions(options: HDMCTransformOptions): this;
	getSource(): HDMCSource | null;
	setSource(source: HDMCSource | null): this;
}

/**
 * `io.registerExtensions([EXTHDMCMorphCompression])`: reading decodes every compressed
 * primitive into ordinary target accessors (bit for bit what `hdmc decode` writes) and keeps the
 * extension, each such primitive marked with the settings read; writing gives untouched read
 * primitives their streams again, codes changed ones with the read settings, and those hdmc()
 * marked with its options (streams byte for byte `hdmc encode`'s).
 */
export declare class EXTHDMCMorphCompression extends Extension {
	/** 'EXT_hdmc_morph_compression' */
	static readonly EXTENSION_NAME: string;
	readonly extensionName: string;
	readonly prewriteTypes: PropertyType[];
	createPrimitiveSettings(): HDMCPrimitiveSettings;
	read(context: ReaderContext): this;
	prewrite(context: WriterContext, propertyType: PropertyType): this;
	write(context: WriterContext): this;
}

/** A transform for `document.transform(hdmc(options))`: marks every morph primitive for compression on write. */
export declare function hdmc(options?: HDMCTransformOptions): Transform;
