// Headless chromium for the page's browser tests: Debian's chromium driven by playwright-core,
// WebGL on SwiftShader, and nothing that reaches the network on its own.
import { chromium } from '../tools/node_modules/playwright-core/index.mjs';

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
