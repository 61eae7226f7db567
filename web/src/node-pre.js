// Prepended to Emscripten's module code by build.sh (--pre-js). Under Node the ES module build
// of Emscripten 3.1.6 reads __dirname, which ES modules lack; it is derived from the module's
// own URL (_scriptDir, import.meta.url). Function-scoped, so nothing leaks into the host.
// eslint-disable-next-line no-var, no-unused-vars
var __dirname = typeof _scriptDir === 'string' && _scriptDir.startsWith( 'file:' )
	? decodeURIComponent( new URL( '.', _scriptDir ).pathname ) : '';
