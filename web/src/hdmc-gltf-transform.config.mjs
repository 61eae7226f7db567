// A config for the glTF Transform CLI (@gltf-transform/cli) that registers
// EXT_hdmc_morph_compression next to its own extensions and adds an `hdmc` command:
//
//   gltf-transform inspect in.glb --config node_modules/hdmc-three/dist/hdmc-gltf-transform.config.mjs
//   gltf-transform weld in.glb out.glb --config ...      (hdmc files stay hdmc: untouched streams
//                                                         kept, changed primitives coded again)
//   gltf-transform hdmc in.glb out.glb --step 0.001 --config ...
//
// The CLI replaces its extension list with the config's, so the config lists them all.
import { ALL_EXTENSIONS, EXTMeshoptCompression } from '@gltf-transform/extensions';
import { EXTHDMCMorphCompression, hdmc, ready } from './hdmc-gltf-transform.mjs';

await ready;

const OPTIONS = [ 'step', 'rms', 'structure', 'mode', 'base', 'normals', 'normalStep', 'deadzone' ];

export default {
	extensions: [ ...ALL_EXTENSIONS, EXTHDMCMorphCompression ],
	onProgramReady: ( { program, io, Session } ) => {

		program
			.command( 'hdmc', 'Compress morph targets with EXT_hdmc_morph_compression' )
			.help( 'Codes the POSITION (and NORMAL / TANGENT) morph targets of every triangle primitive as HDMC\n' +
				'streams, with the defaults of `hdmc encode`: one step per mesh (bounding-box diagonal / 1000),\n' +
				'the smallest of five prediction structures, best mode, the base from the stream for every\n' +
				'indexed primitive (its other attributes with EXT_meshopt_compression).' )
			.argument( '<input>', 'Path to read glTF 2.0 (.glb, .gltf) model' )
			.argument( '<output>', 'Path to write output' )
			.option( '--step <step>', 'Quantizer step (default: per mesh, bounding-box diagonal / 1000)', { validator: program.NUMBER } )
			.option( '--rms <rms>', 'Instead of --step: the largest step whose RMS over the target frames is <= rms', { validator: program.NUMBER } )
			.option( '--structure <structure>', 'ipp, ibp, ltr, hmocc or base (default: try all, keep the smallest)', { validator: [ 'ipp', 'ibp', 'ltr', 'hmocc', 'base' ] } )
			.option( '--mode <mode>', 'best (default) or paper', { validator: [ 'best', 'paper' ] } )
			.option( '--base <base>', 'auto (default), stream or plain', { validator: [ 'auto', 'stream', 'plain' ] } )
			.option( '--normals <normals>', 'NORMAL / TANGENT targets: compress (default), keep or drop', { validator: [ 'compress', 'keep', 'drop' ] } )
			.option( '--normal-step <step>', 'Step of the NORMAL / TANGENT streams (default 1/128)', { validator: program.NUMBER } )
			.option( '--deadzone <t>', 'Best mode rounding offset, 0 to 0.5 (default 0.3)', { validator: program.NUMBER } )
			.action( ( { args, options, logger } ) => {

				const o = {};
				for ( const key of OPTIONS ) if ( options[ key ] !== undefined ) o[ key ] = options[ key ];
				// Other attributes of a stream-base primitive with EXT_meshopt_compression, as the CLI.
				return Session.create( io, logger, args.input, args.output ).transform( hdmc( { ...o, meshopt: EXTMeshoptCompression } ) );

			} );

	},
};
