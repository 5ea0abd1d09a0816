// SPDX-License-Identifier: MIT
// Browser test of `geotrack report`: opens a report headless in Debian's Chromium from file://
// (playwright-core drives it) and checks what a person would: no console errors and no network
// request; the numbers shown for a chosen vehicle equal the dataset CSV's; clicking its trajectory
// opens its profile, whose points are CSV rows; hovering names it; moving the time slider moves
// the vehicles; a space-time line, a finding and a conflict link back to their vehicle or frames; the
// Measures view shows what `geotrack measures` wrote (its approaches and OD matrix equal the files); a
// screenshot of each view is written and checked to be non-blank. The browser is closed on every
// exit path (finally, signals, watchdog).
// Usage: node report_browser_test.js REPORT.html DATASET.csv OUT_DIR [--expect-log] [--expect-raw]
//        [--batch-index batch_report.html]  (also: the batch index lists the video and links its report)
//        [--measures DIR]  (the Measures view shows DIR's summary.json, od_matrix.csv and conflicts.csv)
'use strict';
const path = require('path');
const fs = require('fs');
const os = require('os');
const { chromium } = require(path.join(__dirname, '../../src/report/node_modules/playwright-core'));

const [reportPath, csvPath, outDir, ...flags] = process.argv.slice(2);
const expectLog = flags.includes('--expect-log');
const expectRaw = flags.includes('--expect-raw');
const indexPath = flags.includes('--batch-index') ? flags[flags.indexOf('--batch-index') + 1] : null;
const measuresDir = flags.includes('--measures') ? flags[flags.indexOf('--measures') + 1] : null;
if (!reportPath || !csvPath || !outDir) { console.error('usage: node report_browser_test.js REPORT.html DATASET.csv OUT_DIR'); process.exit(2); }
fs.mkdirSync(outDir, { recursive: true });

let failures = 0, checks = 0;
const check = (ok, what) => { ++checks; if (!ok) { ++failures; console.log('FAIL: ' + what); } else console.log('ok: ' + what); };

// ----- the CSV, read independently of geotrack
function readCsv(p) {
  const lines = fs.readFileSync(p, 'utf8').split('\n').filter((l) => l.trim() !== '');
  const header = lines[0].split(',');
  const col = (name) => header.indexOf(name);
  const rows = lines.slice(1).map((l) => l.split(','));
  return { header, col, rows };
}
function vehicleStats(csv, id) {
  const c = csv.col;
  const rows = csv.rows.filter((r) => Number(r[c('Vehicle_ID')]) === id).sort((a, b) => Number(a[c('Frame_Number')]) - Number(b[c('Frame_Number')]));
  const sp = rows.map((r) => r[c('Vehicle_Speed')]).filter((v) => v !== '').map(Number);
  const ac = rows.map((r) => r[c('Vehicle_Acceleration')]).filter((v) => v !== '').map(Number);
  let dist = 0;
  for (let k = 1; k < rows.length; ++k)
    dist += Math.hypot(Number(rows[k][c('Local_X')]) - Number(rows[k - 1][c('Local_X')]), Number(rows[k][c('Local_Y')]) - Number(rows[k - 1][c('Local_Y')]));
  const byFrame = new Map(rows.map((r) => [Number(r[c('Frame_Number')]), r]));
  return {
    rows, byFrame, n: rows.length,
    cls: Number(rows[0][c('Vehicle_Class')]),
    length: Number(rows[0][c('Vehicle_Length')]), width: Number(rows[0][c('Vehicle_Width')]),
    mean: sp.reduce((s, v) => s + v, 0) / sp.length, max: Math.max(...sp), amax: Math.max(...ac.map(Math.abs)),
    f0: Number(rows[0][c('Frame_Number')]), f1: Number(rows[rows.length - 1][c('Frame_Number')]), dist,
  };
}

let ctx = null, userDir = null;
async function closeBrowser() {
  const c = ctx; ctx = null;
  if (c) { try { await c.close(); } catch (e) { /* already gone */ } }
  if (userDir) { fs.rmSync(userDir, { recursive: true, force: true }); userDir = null; }
}
for (const sig of ['SIGINT', 'SIGTERM', 'SIGHUP']) process.on(sig, () => { closeBrowser().finally(() => process.exit(130)); });
const watchdog = setTimeout(() => { console.log('FAIL: watchdog: the test took over 150 s'); closeBrowser().finally(() => process.exit(1)); }, 150000);

/** Pixel statistics of a PNG, computed in the page (canvas), for the non-blank check. */
async function imageStats(page, png) {
  return page.evaluate(async (b64) => {
    const img = new Image();
    img.src = 'data:image/png;base64,' + b64;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const colours = new Set();
    let s = 0, s2 = 0, n = 0;
    for (let i = 0; i < d.length; i += 4 * 7) {
      const y = 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2];
      s += y; s2 += y * y; ++n;
      if (colours.size < 5000) colours.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
    }
    const mean = s / n;
    return { w: c.width, h: c.height, colours: colours.size, sd: Math.sqrt(Math.max(0, s2 / n - mean * mean)) };
  }, png.toString('base64'));
}
async function shot(page, name, locator) {
  const file = path.join(outDir, name + '.png');
  const png = locator ? await locator.screenshot({ path: file }) : await page.screenshot({ path: file });
  const st = await imageStats(page, png);
  check(st.w > 100 && st.h > 60 && st.colours >= 40 && st.sd > 4, `screenshot ${name}.png is not blank (${st.w}x${st.h}, ${st.colours} colours, sd ${st.sd.toFixed(1)})`);
}

async function main() {
  userDir = fs.mkdtempSync(path.join(os.tmpdir(), 'geotrack-chromium-'));
  const t0 = Date.now();
  ctx = await chromium.launchPersistentContext(userDir, {
    executablePath: '/usr/bin/chromium', headless: true, viewport: { width: 1500, height: 1000 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  const page = await ctx.newPage();
  const errors = [], network = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('request', (r) => { const u = r.url(); if (!u.startsWith('file:') && !u.startsWith('data:') && !u.startsWith('blob:')) network.push(u); });
  const url = 'file://' + path.resolve(reportPath);
  await page.goto(url);
  await page.waitForFunction(() => window.geotrackReport && window.geotrackReport.ready, null, { timeout: 60000 });
  console.log(`loaded ${reportPath} (${(fs.statSync(reportPath).size / 1e6).toFixed(2)} MB) in ${Date.now() - t0} ms, browser start included`);
  const csv = readCsv(csvPath);
  const data = await page.evaluate(() => ({ ids: window.geotrackReport.data.veh.id, rows: window.geotrackReport.data.veh.rows, dist: window.geotrackReport.data.veh.dist, classes: window.geotrackReport.data.meta.classes, fps: window.geotrackReport.data.meta.fps, nfind: window.geotrackReport.data.findings.length }));
  const csvIds = [...new Set(csv.rows.map((r) => Number(r[csv.col('Vehicle_ID')])))].sort((a, b) => a - b);
  check(JSON.stringify(data.ids) === JSON.stringify(csvIds), `the report lists the CSV's ${csvIds.length} vehicles`);
  check(data.rows.reduce((s, v) => s + v, 0) === csv.rows.length, `its row counts add up to the CSV's ${csv.rows.length} rows`);

  // ----- choose a vehicle whose drawn path can be clicked (the longest one that is not under another)
  const map = page.locator('#map');
  const box = await map.boundingBox();
  const order = data.ids.map((id, k) => [id, data.dist[k]]).sort((a, b) => b[1] - a[1]).map((x) => x[0]);  // the longest paths first
  let chosen = null, at = null;
  for (const id of order.slice(0, 60)) {
    for (const frac of [0.5, 0.3, 0.7, 0.15, 0.85]) {
      const p = await page.evaluate(([i, fr]) => window.geotrackReport.pathPoint(i, fr), [id, frac]);
      if (!p || p.x < 5 || p.y < 5 || p.x > box.width - 5 || p.y > box.height - 5) continue;
      // a point where no other vehicle's drawn path passes within 8 px, so the click is unambiguous
      const near = await page.evaluate(([x, y]) => window.geotrackReport.pickAll(x, y, 8), [p.x, p.y]);
      if (near.length === 1 && near[0] === id) { chosen = id; at = p; break; }
    }
    if (chosen !== null) break;
  }
  check(chosen !== null, `a vehicle's trajectory can be picked on the map (vehicle ${chosen})`);
  if (chosen === null) return;
  await shot(page, 'view_map_by_class', page.locator('#map-panel'));
  // hover: the tooltip names the vehicle (the screenshot may have scrolled: measure again)
  await map.scrollIntoViewIfNeeded();
  const mb = await map.boundingBox();
  box.x = mb.x, box.y = mb.y;
  await page.mouse.move(box.x + at.x, box.y + at.y);
  const tipText = await page.locator('#map-tip').textContent();
  check((await page.locator('#map-tip').isVisible()) && tipText.startsWith(`ID ${chosen} `), `hovering its trajectory shows its ID, class, size and speed ("${tipText}")`);
  // click: the profile opens
  await page.mouse.click(box.x + at.x, box.y + at.y);
  const shownId = await page.locator('#vehicle [data-field=id]').textContent();
  check(Number(shownId) === chosen, `clicking its trajectory opens its profile (vehicle ${shownId})`);
  check((await page.locator('#vehicle .profile canvas').count()) >= 2, 'the profile has the speed and acceleration plots');
  // the numbers shown equal the CSV's
  const st = vehicleStats(csv, chosen);
  const shown = {};
  for (const k of ['class', 'length', 'width', 'mean_speed', 'max_speed', 'max_accel', 'frames', 'rows', 'distance'])
    shown[k] = await page.locator(`#vehicle [data-field=${k}]`).textContent();
  const expected = {
    class: data.classes[st.cls], length: st.length.toFixed(2), width: st.width.toFixed(2), mean_speed: st.mean.toFixed(2),
    max_speed: st.max.toFixed(2), max_accel: st.amax.toFixed(2), frames: `${st.f0}–${st.f1}`, rows: String(st.n), distance: st.dist.toFixed(1),
  };
  for (const k of Object.keys(expected)) check(shown[k] === expected[k], `vehicle ${chosen} ${k}: shown "${shown[k]}", CSV "${expected[k]}"`);
  // every plotted profile point is a CSV row of the vehicle, with its speed and acceleration
  const prof = await page.evaluate(() => window.geotrackReport.profile());
  let same = 0, diff = 0;
  const cv = csv.col;
  prof.t.forEach((t, k) => {
    const r = st.byFrame.get(Math.round(t * data.fps));
    const num = (s) => (s === '' ? null : Number(s));
    if (r && num(r[cv('Vehicle_Speed')]) === prof.speed[k] && num(r[cv('Vehicle_Acceleration')]) === prof.accel[k]) ++same; else ++diff;
  });
  check(diff === 0 && same >= 2 && same <= st.n, `all ${same} plotted profile points are the CSV's rows (${st.n} rows, ${diff} differ)`);
  await shot(page, 'view_vehicle_profile', page.locator('#vehicle'));
  await shot(page, 'view_map_selected', page.locator('#map-panel'));
  if (expectRaw) check((await page.evaluate(() => !!window.geotrackReport.data.raw)), 'the raw vs stabilised paths are in the report');

  // ----- the time slider moves the vehicles
  const f0 = st.f0, f1 = st.f1;
  await page.evaluate((f) => window.geotrackReport.setFrame(f), f0);
  const before = await page.evaluate(() => window.geotrackReport.drawnVehicles());
  const label0 = await page.locator('#frame-label').textContent();
  const png0 = await map.screenshot();
  // drag the slider's thumb with the mouse, as a person would
  const sl = page.locator('#slider');
  const sb = await sl.boundingBox();
  const [minF, maxF] = await page.evaluate(() => [Number(document.getElementById('slider').min), Number(document.getElementById('slider').max)]);
  const target = Math.round(f0 + 0.4 * (f1 - f0));
  const fx = (f) => sb.x + 8 + (f - minF) / Math.max(1, maxF - minF) * (sb.width - 16);
  await page.mouse.move(fx(f0), sb.y + sb.height / 2);
  await page.mouse.down();
  await page.mouse.move(fx(target), sb.y + sb.height / 2, { steps: 8 });
  await page.mouse.up();
  const frameNow = await page.evaluate(() => window.geotrackReport.frame());
  const after = await page.evaluate(() => window.geotrackReport.drawnVehicles());
  const label1 = await page.locator('#frame-label').textContent();
  check(frameNow > f0 && label1 !== label0 && label1.includes(`frame ${frameNow} `), `dragging the time slider moves the frame (${f0} -> ${frameNow}: "${label1}")`);
  const pos0 = new Map(before.map((v) => [v.id, v])), moved = after.filter((v) => pos0.has(v.id) && Math.hypot(v.x - pos0.get(v.id).x, v.y - pos0.get(v.id).y) > 1);
  const me0 = pos0.get(chosen), me1 = after.find((v) => v.id === chosen);
  check(me0 && me1 && Math.hypot(me1.x - me0.x, me1.y - me0.y) > 1, `the chosen vehicle moved on the map (${me0 && me0.x.toFixed(0)},${me0 && me0.y.toFixed(0)} -> ${me1 && me1.x.toFixed(0)},${me1 && me1.y.toFixed(0)})`);
  check(moved.length >= 1, `${moved.length} of ${after.length} drawn vehicles moved`);
  const png1 = await map.screenshot();
  check(!png0.equals(png1), 'the map image changed with the slider');
  await shot(page, 'view_time_slider', page.locator('#map-panel'));

  // ----- speed colouring
  await page.evaluate(() => window.geotrackReport.setColorBy('speed'));
  await shot(page, 'view_map_by_speed', page.locator('#map-panel'));

  // ----- space-time diagrams: click a line, get its vehicle
  await page.click('nav.tabs button[data-tab=st]');
  const stLine = await page.evaluate(() => {
    const items = window.geotrackReport.stItems;
    for (let n = 0; n < items.length; ++n) {
      const it = items[n];
      const sel = window.geotrackReport.selectedId();
      for (const s of it.segs || []) {
        const vi = s[4], id = window.geotrackReport.data.veh.id[vi];
        if (id === sel || Math.hypot(s[2] - s[0], s[3] - s[1]) < 4) continue;
        const x = (s[0] + s[2]) / 2, y = (s[1] + s[3]) / 2;
        // only a point where no other vehicle's line passes within 8 px
        const near = it.pickAll(x, y, 8);
        if (near.length !== 1 || near[0] !== vi) continue;
        return { lane: n, x, y, id };
      }
    }
    return null;
  });
  check(stLine !== null, 'the space-time diagrams have lines');
  if (stLine) {
    const cvs = page.locator('#st-lanes canvas').nth(stLine.lane);
    await cvs.scrollIntoViewIfNeeded();
    const cb = await cvs.boundingBox();
    await page.mouse.click(cb.x + stLine.x, cb.y + stLine.y);
    const sel = await page.evaluate(() => window.geotrackReport.selectedId());
    check(sel === stLine.id, `clicking a space-time line selects its vehicle (${stLine.id}, selected ${sel})`);
  }
  await shot(page, 'view_space_time', page.locator('#view-st'));

  // ----- registration
  await page.click('nav.tabs button[data-tab=reg]');
  const regCanvas = await page.locator('#reg-plot canvas').count();
  check(regCanvas >= 1, 'the registration view has its plot');
  await shot(page, 'view_registration', page.locator('#view-reg'));

  // ----- flight log
  await page.click('nav.tabs button[data-tab=log]');
  if (expectLog) check((await page.locator('#log-plots canvas').count()) >= 4, 'the flight-log view has its 4 plots');
  await shot(page, 'view_flight_log', page.locator('#view-log'));

  // ----- findings: each links to its vehicle or frames
  await page.click('nav.tabs button[data-tab=findings]');
  const findings = await page.evaluate(() => window.geotrackReport.data.findings);
  check((await page.locator('#findings tbody tr').count()) === findings.length, `the findings list shows all ${findings.length} findings`);
  const fv = findings.findIndex((f) => f.vehicle_id >= 0), ff = findings.findIndex((f) => f.vehicle_id < 0);
  if (fv >= 0) {
    await page.click(`#findings a[data-finding="${fv}"]`);
    check((await page.evaluate(() => window.geotrackReport.selectedId())) === findings[fv].vehicle_id, `a vehicle finding selects vehicle ${findings[fv].vehicle_id}`);
    await page.click('nav.tabs button[data-tab=findings]');
  }
  if (ff >= 0) {
    await page.click(`#findings a[data-finding="${ff}"]`);
    const fr = await page.evaluate(() => window.geotrackReport.frame());
    check(fr === Math.max(findings[ff].first_frame, await page.evaluate(() => window.geotrackReport.data.meta.first_frame)) ||
      fr === Math.min(findings[ff].first_frame, await page.evaluate(() => window.geotrackReport.data.meta.last_frame)), `a frame finding moves the slider to its first frame (${findings[ff].first_frame}, now ${fr})`);
    await page.click('nav.tabs button[data-tab=findings]');
  }
  await shot(page, 'view_findings', page.locator('#view-findings'));

  // ----- measures: the view shows the measures folder's numbers; a conflict links to its vehicle and time
  await page.click('nav.tabs button[data-tab=measures]');
  if (!measuresDir) {
    check((await page.locator('#no-measures').count()) === 1, 'without measures the Measures view says how to make them');
  } else {
    const summary = JSON.parse(fs.readFileSync(path.join(measuresDir, 'summary.json'), 'utf8'));
    const approaches = summary.approaches || [];
    check((await page.locator('#measures-approaches tbody tr').count()) === approaches.length, `the approaches table lists the summary's ${approaches.length} approaches`);
    if (approaches.length) {
      const first = await page.locator('#measures-approaches tbody tr').first().locator('td').allTextContents();
      check(first[0] === approaches[0].gate && Number(first[1]) === approaches[0].max_queue_vehicles, `approach ${approaches[0].gate}: max queue ${first[1]} (summary ${approaches[0].max_queue_vehicles})`);
    }
    const od = readCsv(path.join(measuresDir, 'od_matrix.csv'));
    const odShown = await page.locator('#measures-od tbody tr').evaluateAll((trs) => trs.map((tr) => [...tr.children].map((td) => td.textContent)));
    check(odShown.length === od.rows.length && odShown.every((r, k) => r.slice(0, od.header.length).join(',') === od.rows[k].join(',')), `the OD matrix shows od_matrix.csv's ${od.rows.length} rows`);
    const conflicts = readCsv(path.join(measuresDir, 'conflicts.csv'));
    check((await page.locator('#measures-conflicts tbody tr').count()) === conflicts.rows.length || (conflicts.rows.length === 0 && (await page.locator('#no-conflicts').count()) === 1), `the conflict list shows conflicts.csv's ${conflicts.rows.length} conflicts`);
    if (conflicts.rows.length) {
      const c = conflicts.col, r = conflicts.rows[0];
      await page.click('#measures-conflicts a[data-conflict="0"]');
      const sel = await page.evaluate(() => window.geotrackReport.selectedId());
      const fr = await page.evaluate(() => window.geotrackReport.frame());
      const want = Math.round(Number(r[c('Time_s')]) * data.fps);
      check(sel === Number(r[c('Vehicle_A')]) && Math.abs(fr - want) <= 1, `a conflict selects vehicle ${r[c('Vehicle_A')]} (selected ${sel}) at its time (frame ${fr}, expected ${want})`);
      await page.click('nav.tabs button[data-tab=measures]');
    }
    if (summary.approaches && summary.approaches.length) check((await page.locator('#queue-plot canvas').count()) >= 1, 'the Measures view has the queue plot');
    await shot(page, 'view_measures', page.locator('#view-measures'));
  }

  // ----- provenance, the CSV link, the whole page
  await page.click('nav.tabs button[data-tab=prov]');
  const provText = await page.locator('#view-prov').textContent();
  check(provText.includes('geotrack ') && provText.includes(path.basename(csvPath)), 'the provenance names the generator and the CSV');
  await shot(page, 'view_provenance', page.locator('#view-prov'));
  const href = await page.locator('#csv-link').getAttribute('href');
  const csvFile = path.resolve(path.dirname(reportPath), decodeURIComponent(href));
  check(fs.existsSync(csvFile) && fs.statSync(csvFile).size === fs.statSync(csvPath).size, `the full-data link ${href} points to the CSV`);
  await page.click('nav.tabs button[data-tab=st]');
  await shot(page, 'page');
  if (indexPath) {
    await page.goto('file://' + path.resolve(indexPath));
    await page.waitForFunction(() => window.geotrackReport && window.geotrackReport.ready, null, { timeout: 30000 });
    const rows = await page.locator('#batch tbody tr').count();
    const link = await page.locator('#batch tbody a').first().getAttribute('href');
    const target = link ? path.resolve(path.dirname(indexPath), decodeURIComponent(link)) : '';
    check(rows >= 1 && target === path.resolve(reportPath), `the batch index lists ${rows} video(s) and links this report (${link})`);
    await shot(page, 'view_batch_index');
  }
  check(errors.length === 0, `no console errors (${errors.length}: ${errors.slice(0, 3).join(' | ')})`);
  check(network.length === 0, `no network request (${network.slice(0, 3).join(', ')})`);
}

main().catch((e) => { ++failures; console.log('FAIL: ' + (e && e.stack ? e.stack : e)); })
  .finally(async () => {
    await closeBrowser();
    clearTimeout(watchdog);
    console.log(`${checks - failures} passed, ${failures} failed`);
    process.exit(failures ? 1 : 0);
  });
