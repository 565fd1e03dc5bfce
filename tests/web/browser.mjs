// Headless chromium for the page's browser tests: Debian's chromium driven by playwright-core,
// WebGL on SwiftShader, and nothing that reaches the network on its own.
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { after, before } from 'node:test';
import { chromium } from '../tools/node_modules/playwright-core/index.mjs';
import { startServer } from '../server/helpers.mjs';

const chromiumBin = process.env.NONOBTUSE_CHROMIUM ?? '/usr/bin/chromium';

// A persistent context with its profile in `profileDir` (the caller removes it).
export function launchChromium(profileDir) {
  return chromium.launchPersistentContext(profileDir, {
    executablePath: chromiumBin,
    headless: true,
    viewport: { width: 1280, height: 1000 },
    timeout: 30_000,
    args: [
      '--no-sandbox',
      '--disable-gpu',
      // WebGL without a GPU: ANGLE on SwiftShader, the software rasteriser chromium ships.
      '--use-angle=swiftshader',
      '--enable-unsafe-swiftshader',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-default-apps',
      '--disable-sync',
      '--disable-extensions',
      '--disable-breakpad',
      '--disable-domain-reliability',
      '--no-first-run',
      '--no-default-browser-check',
      '--metrics-recording-only',
      '--disable-features=Translate,OptimizationHints,MediaRouter,AutofillServerCommunication',
    ],
  });
}

// The suite's server and browser: started before its tests, stopped after them (the server must
// exit cleanly). Returns an object whose `server` and `context` are set once started.
export function withServerAndBrowser() {
  const fixture = { server: null, context: null };
  let profileDir;
  before(async () => {
    fixture.server = await startServer();
    profileDir = mkdtempSync(path.join(os.tmpdir(), 'nonobtuse-chromium-'));
    fixture.context = await launchChromium(profileDir);
  });
  after(async () => {
    await fixture.context?.close();
    if (profileDir) rmSync(profileDir, { recursive: true, force: true });
    assert.equal((await fixture.server.stop()).code, 0);
  });
  return fixture;
}

// A new page at `url` of the fixture's server, with the page errors and console errors it
// reports collected in `problems`.
export async function openPage(fixture, url = '/') {
  const page = await fixture.context.newPage();
  const problems = [];
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('console', (m) => m.type() === 'error' && problems.push(`console: ${m.text()}`));
  await page.goto(`${fixture.server.url}${url}`, { waitUntil: 'load', timeout: 30_000 });
  return { page, problems };
}
