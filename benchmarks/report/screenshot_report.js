// SPDX-License-Identifier: MIT
// Writes a screenshot of a report (the README's figure): the map with one vehicle selected (the
// longest-travelling one with a lane change, else the longest), the time slider at the middle of
// its trajectory, and the space-time diagrams below. Usage: node screenshot_report.js REPORT.html OUT.png
'use strict';
const path = require('path');
const fs = require('fs');
const os = require('os');
const { chromium } = require(path.join(__dirname, '../../src/report/node_modules/playwright-core'));
const [report, out] = process.argv.slice(2);
const userDir = fs.mkdtempSync(path.join(os.tmpdir(), 'geotrack-shot-'));
let ctx = null;
(async () => {
  ctx = await chromium.launchPersistentContext(userDir, {
    executablePath: '/usr/bin/chromium', headless: true, viewport: { width: 1600, height: 1080 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  const page = await ctx.newPage();
  await page.goto('file://' + path.resolve(report));
  await page.waitForFunction(() => window.geotrackReport && window.geotrackReport.ready);
  await page.evaluate(() => {
    const r = window.geotrackReport, V = r.data.veh;
    let best = -1, bestScore = -1;
    for (let i = 0; i < V.id.length; ++i) {
      const score = V.dist[i] * (V.lanes[i].length ? 10 : 1);
      if (score > bestScore) { bestScore = score; best = i; }
    }
    r.setColorBy('speed');
    r.select(V.id[best]);
    r.setFrame((V.f0[best] + V.f1[best]) >> 1);
    r.showTab('st');
    const sel = document.getElementById('st-section');
    const lane = V.lanes[best][0];
    if (lane && sel) { sel.value = lane[1]; sel.dispatchEvent(new Event('change')); }
  });
  await page.screenshot({ path: out });
})().catch((e) => { console.error(e); process.exitCode = 1; })
  .finally(async () => { if (ctx) await ctx.close().catch(() => {}); fs.rmSync(userDir, { recursive: true, force: true }); });
