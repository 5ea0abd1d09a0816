// SPDX-License-Identifier: MIT
// Measures how a `geotrack report` page renders in headless Chromium (not a test): file size,
// load time (navigation to the page's ready flag, median of --runs fresh pages), time-slider
// frame rate (steps of the slider, each drawn in its own animation frame) and the redraw of the
// whole trajectory layer (pan, zoom, colour change). Prints one JSON object.
// Usage: node measure_report.js REPORT.html [--runs 3] [--steps 600]
'use strict';
const path = require('path');
const fs = require('fs');
const os = require('os');
const { chromium } = require(path.join(__dirname, '../../src/report/node_modules/playwright-core'));
const args = process.argv.slice(2);
const report = args[0];
const opt = (k, d) => { const i = args.indexOf(k); return i >= 0 ? Number(args[i + 1]) : d; };
const runs = opt('--runs', 3), steps = opt('--steps', 600);
let ctx = null;
const userDir = fs.mkdtempSync(path.join(os.tmpdir(), 'geotrack-measure-'));
const close = async () => { if (ctx) { const c = ctx; ctx = null; await c.close().catch(() => {}); } fs.rmSync(userDir, { recursive: true, force: true }); };
for (const s of ['SIGINT', 'SIGTERM']) process.on(s, () => close().finally(() => process.exit(130)));
(async () => {
  ctx = await chromium.launchPersistentContext(userDir, {
    executablePath: '/usr/bin/chromium', headless: true, viewport: { width: 1500, height: 1000 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  const loads = [];
  let page = null;
  for (let r = 0; r < runs; ++r) {
    if (page) await page.close();
    page = await ctx.newPage();
    const t0 = Date.now();
    await page.goto('file://' + path.resolve(report), { timeout: 300000 });
    await page.waitForFunction(() => window.geotrackReport && window.geotrackReport.ready, null, { timeout: 120000, polling: 20 });
    loads.push(Date.now() - t0);
  }
  const info = await page.evaluate(() => {
    const d = window.geotrackReport.data;
    return { vehicles: d.veh.id.length, csv_rows: d.meta.rows, drawn_rows: d.trk.f.length, frames: d.meta.last_frame - d.meta.first_frame + 1,
      js_heap_mb: performance.memory ? performance.memory.usedJSHeapSize / 1e6 : null };
  });
  // the slider over the busiest part: start at the middle of the flight
  await page.evaluate(() => window.geotrackReport.setFrame((window.geotrackReport.data.meta.first_frame + window.geotrackReport.data.meta.last_frame) >> 1));
  const slider = await page.evaluate((n) => window.geotrackReport.benchmarkSlider(n), steps);
  const active = await page.evaluate(() => window.geotrackReport.drawnVehicles().length);
  const stepMs = await page.evaluate((n) => window.geotrackReport.benchmarkFrames(n), steps);
  const layerClass = await page.evaluate(() => window.geotrackReport.benchmarkLayer(5));
  await page.evaluate(() => window.geotrackReport.setColorBy('speed'));
  const layerSpeed = await page.evaluate(() => window.geotrackReport.benchmarkLayer(5));
  loads.sort((a, b) => a - b);
  console.log(JSON.stringify({
    report, bytes: fs.statSync(report).size, ...info, load_ms: loads, load_ms_median: loads[loads.length >> 1],
    slider_steps: slider.frames, slider_fps: Number(slider.fps.toFixed(1)), slider_step_ms: Number(stepMs.toFixed(2)), vehicles_drawn_at_end: active,
    layer_redraw_ms_by_class: Number(layerClass.toFixed(1)), layer_redraw_ms_by_speed: Number(layerSpeed.toFixed(1)),
  }, null, 1));
})().catch((e) => { console.error(e); process.exitCode = 1; }).finally(close);
