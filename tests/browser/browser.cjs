// Shared harness of the headless-browser checks: opens a page duet wrote in Debian's
// Chromium through playwright-core, records every console error and uncaught exception, and
// gives the check script the page. CommonJS so NODE_PATH (the build's node_modules) resolves.
'use strict';
const { chromium } = require('playwright-core');
const path = require('path');

// Runs `check(page, report)` on `file`; exits 0 when the page logged no error and every
// report.expect() held, 1 otherwise, printing each failure.
async function checkPage(file, check, { width = 1000, height = 800 } = {}) {
  const failures = [];
  const errors = [];
  const browser = await chromium.launch({
    executablePath: process.env.DUET_CHROMIUM || '/usr/bin/chromium',
    args: ['--no-sandbox', '--use-gl=angle', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  try {
    const page = await browser.newPage({ viewport: { width, height } });
    page.on('console', (message) => {
      if (message.type() === 'error') errors.push(`console error: ${message.text()}`);
    });
    page.on('pageerror', (error) => errors.push(`uncaught: ${error.message}`));
    page.on('requestfailed', (request) => errors.push(`request failed: ${request.url()}`));
    // Any request leaving the file is a failure: the page must be self-contained.
    await page.route('**/*', (route) => {
      const url = route.request().url();
      if (url.startsWith('file:') || url.startsWith('data:') || url.startsWith('blob:')) return route.continue();
      errors.push(`network request: ${url}`);
      return route.abort();
    });
    await page.goto('file://' + path.resolve(file));
    const report = {
      expect(condition, what) {
        if (!condition) failures.push(what);
      },
    };
    await check(page, report);
  } catch (error) {
    failures.push(`check threw: ${error && error.stack ? error.stack : error}`);
  } finally {
    await browser.close();
  }
  for (const e of errors) console.log(e);
  for (const f of failures) console.log(`FAILED: ${f}`);
  const ok = errors.length === 0 && failures.length === 0;
  console.log(ok ? 'browser check passed' : 'browser check failed');
  process.exitCode = ok ? 0 : 1;
}

module.exports = { checkPage };
