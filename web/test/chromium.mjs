// Headless chromium for the browser tests, one launch for all of them: Debian's chromium (or
// HDMC_CHROMIUM) through playwright-core, a fresh profile (playwright passes it as
// --user-data-dir) so no state leaks between runs, and software GL through SwiftShader.
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

export const chromiumPath = process.env.HDMC_CHROMIUM || '/usr/bin/chromium';

// Resolves to { browser, close }: browser is a persistent BrowserContext; close() closes it and
// removes its profile.
export async function launchBrowser() {

	const profile = mkdtempSync( join( tmpdir(), 'hdmc-chromium-' ) );
	let browser;
	try {

		browser = await chromium.launchPersistentContext( profile, {
			executablePath: chromiumPath,
			headless: true,
			viewport: { width: 800, height: 600 },
			args: [ '--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
				'--disable-component-update', '--disable-sync', '--no-first-run',
				'--use-angle=swiftshader', '--enable-unsafe-swiftshader' ],
		} );

	} catch ( e ) {

		rmSync( profile, { recursive: true, force: true } );
		throw e;

	}

	const close = async () => {

		try {

			await browser.close();

		} finally {

			rmSync( profile, { recursive: true, force: true } );

		}

	};
	return { browser, close };

}
