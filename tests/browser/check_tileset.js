// check_tileset.js NODE_MODULES URL OUT.png: opens URL (tileset.html with its query) in
// headless Chromium (/usr/bin/chromium, WebGL through SwiftShader) with playwright-core,
// waits for the page's report, saves a screenshot and prints the report as JSON on the
// last line. Exits 1 on a console error, a page error or a missing report.
'use strict';
const path = require('path');
const fs = require('fs');
const os = require('os');
const { chromium } = require(path.join(process.argv[2], 'playwright-core'));

(async () => {
  const [url, png] = [process.argv[3], process.argv[4]];
  const t0 = Date.now();
  const stamp = (what) => console.log(`check_tileset: ${what} at ${((Date.now() - t0) / 1000).toFixed(1)} s`);
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'tnm-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    viewport: { width: 800, height: 600 },
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
           '--disable-component-update', '--disable-sync', '--use-gl=angle', '--use-angle=swiftshader',
           '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
  });
  const problems = [];
  try {
    const page = context.pages()[0] || (await context.newPage());
    page.on('console', (m) => {
      if (m.type() === 'error') problems.push('console: ' + m.text());
      else console.log('console.' + m.type() + ': ' + m.text());
    });
    page.on('pageerror', (e) => problems.push('pageerror: ' + e.message));
    // Everything comes from the local server: nothing from Cesium ion or elsewhere.
    const origin = new URL(url).origin;
    page.on('request', (r) => {
      const u = r.url();
      if (!u.startsWith(origin + '/') && !u.startsWith('data:') && !u.startsWith('blob:'))
        problems.push('request off the local server: ' + u);
    });
    page.on('requestfailed', (r) => problems.push('request failed: ' + r.url() + ' ' + (r.failure() || {}).errorText));
    stamp('browser started');
    await page.goto(url);
    stamp('page loaded');
    await page.waitForFunction(() => document.title === 'done', null, { timeout: 55000, polling: 200 });
    stamp('report ready');
    const report = JSON.parse(await page.textContent('#report'));
    await page.screenshot({ path: png });
    stamp('screenshot taken');
    report.problems = problems;
    console.log(JSON.stringify(report));
  } finally {
    await context.close();
    fs.rmSync(profile, { recursive: true, force: true });
  }
})().catch((e) => {
  console.error('check_tileset:', e);
  process.exit(1);
});
