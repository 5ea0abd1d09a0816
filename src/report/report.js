// SPDX-License-Identifier: MIT
// The geotrack report page (src/report/report.js): reads the inlined data and draws
// the linked views with uPlot (time series) and a canvas + Flatbush layer (trajectories, space-time
// diagrams). No network: everything it needs is in the page. window.geotrackReport is the page's
// API, used by the browser test (tests/report/) and the rendering measurement.
(function () {
  'use strict';
  const DATA = JSON.parse(document.getElementById('geotrack-data').textContent);
  const BG_URI = document.getElementById('geotrack-background').textContent.trim();
  const KIND = document.body.dataset.kind;
  const CLASS_COLORS = ['#2f7fd0', '#f08c1a', '#2ca02c', '#d62728', '#9467bd', '#8c564b'];
  const SPEED_STOPS = [[0, [215, 25, 28]], [10, [253, 174, 97]], [25, [255, 255, 191]], [40, [171, 217, 233]], [60, [44, 123, 182]]];
  const el = (tag, attrs, ...kids) => {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === 'class') e.className = v;
      else if (k === 'text') e.textContent = v;
      else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
      else e.setAttribute(k, v);
    }
    for (const c of kids) if (c != null) e.append(c);
    return e;
  };
  const fmt = (v, d) => (v == null || !isFinite(v) ? '–' : Number(v).toFixed(d));
  const api = { ready: false, errors: [] };
  window.geotrackReport = api;

  if (KIND === 'batch') { batchPage(); api.ready = true; return; }

  // ---------------------------------------------------------------- data access
  // frames and coordinates come as integer deltas within each vehicle (report/json_out.hpp)
  const undelta = (arr, off, scale) => {
    const out = new Array(arr.length);
    for (let r = 0; r + 1 < off.length; ++r) {
      let prev = 0;
      for (let k = off[r]; k < off[r + 1]; ++k) {
        const d = arr[k];
        if (d == null) { out[k] = null; continue; }
        prev += d;
        out[k] = prev / scale;
      }
    }
    return out;
  };
  const M = DATA.meta, V = DATA.veh, T = DATA.trk, FPS = M.fps;
  T.f = undelta(T.f, T.off, 1); T.x = undelta(T.x, T.off, 10); T.y = undelta(T.y, T.off, 10);
  if (DATA.raw) { const R = DATA.raw; R.f = undelta(R.f, R.off, 1); R.x = undelta(R.x, R.off, 10); R.y = undelta(R.y, R.off, 10); }
  for (const d of DATA.st) { d.t = undelta(d.t, d.off, 100); d.s = undelta(d.s, d.off, 100); }
  if (DATA.reg) DATA.reg.frame = undelta(DATA.reg.frame, [0, DATA.reg.frame.length], 1);
  const NV = V.id.length;
  const className = (c) => (M.classes[c] !== undefined ? M.classes[c] : 'class ' + c);
  const classColor = (c) => CLASS_COLORS[c] || '#777';
  const idIndex = new Map();
  V.id.forEach((id, i) => idIndex.set(id, i));
  const speedRGB = (v) => {
    if (v == null || !isFinite(v)) return [150, 150, 150];
    if (v <= SPEED_STOPS[0][0]) return SPEED_STOPS[0][1];
    for (let k = 1; k < SPEED_STOPS.length; ++k) {
      const [s1, c1] = SPEED_STOPS[k], [s0, c0] = SPEED_STOPS[k - 1];
      if (v <= s1) { const u = (v - s0) / (s1 - s0); return c0.map((x, j) => Math.round(x + u * (c1[j] - x))); }
    }
    return SPEED_STOPS[SPEED_STOPS.length - 1][1];
  };
  const SPEED_BINS = 16, SPEED_MAX = 64;
  const speedBin = (v) => (v == null || !isFinite(v) ? SPEED_BINS : Math.min(SPEED_BINS - 1, Math.max(0, Math.floor(v / SPEED_MAX * SPEED_BINS))));
  const binColor = (b) => (b === SPEED_BINS ? 'rgb(150,150,150)' : 'rgb(' + speedRGB((b + 0.5) * SPEED_MAX / SPEED_BINS).join(',') + ')');
  // metres per orthophoto pixel (vehicle sizes on the time slider), from the CSV's Local vs Ortho coordinates
  const mPerPx = M.m_per_px > 0 ? M.m_per_px : 0.05;

  // ---------------------------------------------------------------- layout
  const main = document.getElementById('main');
  const dur = (M.last_frame - M.first_frame + 1) / FPS;
  const nErr = DATA.findings.filter((f) => f.severity === 'error').length;
  document.getElementById('summary').append(
    `${NV} vehicles · ${M.rows} CSV rows (${T.f.length} drawn) · frames ${M.first_frame}–${M.last_frame} (${fmt(dur, 1)} s at ${fmt(FPS, 3)} fps) · ${DATA.findings.length} findings (${nErr} errors) · `,
    el('a', { href: M.csv_href, id: 'csv-link', text: 'full data: ' + M.csv }));
  const grid = el('div', { class: 'grid' });
  main.append(grid);
  const mapPanel = el('section', { class: 'panel', id: 'map-panel' });
  const vehPanel = el('section', { class: 'panel', id: 'vehicle' });
  grid.append(mapPanel, vehPanel);
  const colorSel = el('select', { id: 'color-by' }, el('option', { value: 'class', text: 'class' }), el('option', { value: 'speed', text: 'speed' }));
  const rawChk = el('input', { type: 'checkbox', id: 'show-raw', checked: '' });
  const dimChk = el('input', { type: 'checkbox', id: 'show-paths', checked: '' });
  const legend = el('div', { id: 'legend' });
  mapPanel.append(el('h2', { text: 'Trajectories over the ' + (DATA.bg.kind === 'none' ? 'orthophoto frame (no background image)' : DATA.bg.kind) }),
    el('div', { class: 'toolbar' }, el('label', {}, 'colour by ', colorSel), el('label', {}, dimChk, 'all trajectories'),
      el('label', {}, rawChk, 'raw vs stabilised path of the selected vehicle'), el('button', { id: 'fit', text: 'fit', onclick: () => { fitView(); redraw(true); } }), legend),
    el('div', { id: 'map-wrap' }, el('canvas', { id: 'map' }), el('div', { class: 'tooltip', id: 'map-tip' })));
  const slider = el('input', { type: 'range', id: 'slider', min: M.first_frame, max: M.last_frame, step: 1, value: M.first_frame });
  const playBtn = el('button', { id: 'play', text: '▶ play' });
  const speedSel = el('select', { id: 'play-speed' }, ...[1, 2, 5, 10, 30].map((x) => el('option', { value: x, text: x + '×' })));
  const frameLabel = el('span', { id: 'frame-label' });
  mapPanel.append(el('div', { id: 'timebar' }, playBtn, speedSel, slider, frameLabel));
  mapPanel.append(el('div', { class: 'hint', text: 'Drag to pan, wheel to zoom; hover a trajectory for its vehicle, click it for its profile. ' +
    `Paths are drawn from the CSV rows kept within ${M.tolerances.path_px} px (speed ${M.tolerances.speed_kmh} km/h, acceleration ${M.tolerances.accel_mps2} m/s²): display only.` }));

  const tabs = el('nav', { class: 'tabs' });
  main.append(tabs);
  const views = {};
  const addTab = (key, label) => {
    const b = el('button', { text: label, 'data-tab': key, onclick: () => showTab(key) });
    tabs.append(b);
    views[key] = { button: b, div: el('section', { class: 'tabview panel', id: 'view-' + key }), shown: null };
    main.append(views[key].div);
    return views[key].div;
  };
  const showTab = (key) => {
    for (const [k, v] of Object.entries(views)) {
      v.button.classList.toggle('active', k === key);
      v.div.classList.toggle('active', k === key);
    }
    if (views[key].shown) views[key].shown();
    api.tab = key;
  };

  // ---------------------------------------------------------------- map
  const canvas = document.getElementById('map'), wrap = document.getElementById('map-wrap'), tip = document.getElementById('map-tip');
  const ctx = canvas.getContext('2d');
  const layer = document.createElement('canvas'), lctx = layer.getContext('2d');
  let bgImg = null;
  const view = { s: 1, tx: 0, ty: 0 };
  let dpr = window.devicePixelRatio || 1;
  const extent = (() => {
    if (DATA.bg.kind !== 'none') return [DATA.bg.x0, DATA.bg.y0, DATA.bg.x0 + DATA.bg.w / DATA.bg.scale, DATA.bg.y0 + DATA.bg.h / DATA.bg.scale];
    let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    for (let k = 0; k < T.x.length; ++k) {
      if (T.x[k] == null || T.y[k] == null) continue;
      x0 = Math.min(x0, T.x[k]); y0 = Math.min(y0, T.y[k]); x1 = Math.max(x1, T.x[k]); y1 = Math.max(y1, T.y[k]);
    }
    if (!isFinite(x0)) return [0, 0, 100, 100];
    const p = 0.03 * Math.max(x1 - x0, y1 - y0);
    return [x0 - p, y0 - p, x1 + p, y1 + p];
  })();
  function resize() {
    dpr = window.devicePixelRatio || 1;
    const w = wrap.clientWidth, h = wrap.clientHeight;
    for (const c of [canvas, layer]) { c.width = Math.max(1, Math.round(w * dpr)); c.height = Math.max(1, Math.round(h * dpr)); }
  }
  function fitView() {
    const w = wrap.clientWidth, h = wrap.clientHeight;
    const [x0, y0, x1, y1] = extent;
    view.s = Math.min(w / (x1 - x0), h / (y1 - y0));
    view.tx = (w - (x1 - x0) * view.s) / 2 - x0 * view.s;
    view.ty = (h - (y1 - y0) * view.s) / 2 - y0 * view.s;
  }
  const toScreen = (x, y) => [x * view.s + view.tx, y * view.s + view.ty];
  const toOrtho = (sx, sy) => [(sx - view.tx) / view.s, (sy - view.ty) / view.s];

  // segment index for hover and click (orthophoto px)
  const nseg = Math.max(0, T.f.length - NV);
  const segVeh = new Int32Array(nseg), segK = new Int32Array(nseg);
  let segIndex = null;
  (function buildIndex() {
    let n = 0;
    for (let i = 0; i < NV; ++i) for (let k = T.off[i]; k + 1 < T.off[i + 1]; ++k) { segVeh[n] = i; segK[n] = k; ++n; }
    if (n === 0) return;
    segIndex = new Flatbush(n);
    for (let j = 0; j < n; ++j) {
      const k = segK[j];
      const ax = T.x[k], ay = T.y[k], bx = T.x[k + 1], by = T.y[k + 1];
      if (ax == null || bx == null) segIndex.add(0, 0, 0, 0);
      else segIndex.add(Math.min(ax, bx), Math.min(ay, by), Math.max(ax, bx), Math.max(ay, by));
    }
    segIndex.finish();
  })();
  function segDist(px, py, k) {
    const ax = T.x[k], ay = T.y[k], bx = T.x[k + 1], by = T.y[k + 1];
    if (ax == null || bx == null) return Infinity;
    const dx = bx - ax, dy = by - ay, L = dx * dx + dy * dy;
    const u = L > 0 ? Math.max(0, Math.min(1, ((px - ax) * dx + (py - ay) * dy) / L)) : 0;
    return Math.hypot(px - ax - u * dx, py - ay - u * dy);
  }
  /** The vehicle whose drawn path passes nearest to a screen point (within 7 px), or -1. */
  function pick(sx, sy) {
    if (!segIndex || !dimChk.checked) return -1;
    const [ox, oy] = toOrtho(sx, sy), r = 7 / view.s;
    let best = -1, bd = Infinity;
    for (const j of segIndex.search(ox - r, oy - r, ox + r, oy + r)) {
      const d = segDist(ox, oy, segK[j]);
      if (d < bd) { bd = d; best = segVeh[j]; }
    }
    return bd <= r ? best : -1;
  }

  let colorBy = 'class', selected = -1, hovered = -1, frame = M.first_frame;
  function drawLayer() {
    const c = lctx;
    c.setTransform(1, 0, 0, 1, 0, 0);
    c.fillStyle = '#2a2f36';
    c.fillRect(0, 0, layer.width, layer.height);
    c.setTransform(dpr * view.s, 0, 0, dpr * view.s, dpr * view.tx, dpr * view.ty);
    if (bgImg) {
      const b = DATA.bg;
      c.imageSmoothingEnabled = true;
      c.drawImage(bgImg, b.x0, b.y0, b.w / b.scale, b.h / b.scale);
      c.setTransform(1, 0, 0, 1, 0, 0);
      c.fillStyle = 'rgba(0,0,0,0.18)';
      c.fillRect(0, 0, layer.width, layer.height);
      c.setTransform(dpr * view.s, 0, 0, dpr * view.s, dpr * view.tx, dpr * view.ty);
    }
    if (!dimChk.checked) return;
    c.lineWidth = 1.6 / view.s;
    c.lineJoin = 'round';
    c.globalAlpha = 0.85;
    if (colorBy === 'class') {
      const byClass = new Map();
      for (let i = 0; i < NV; ++i) { const k = V.cls[i]; if (!byClass.has(k)) byClass.set(k, []); byClass.get(k).push(i); }
      for (const [cls, list] of byClass) {
        c.strokeStyle = classColor(cls);
        c.beginPath();
        for (const i of list) tracePath(c, T.off[i], T.off[i + 1]);
        c.stroke();
      }
    } else {
      const paths = [];
      for (let b = 0; b <= SPEED_BINS; ++b) paths.push(new Path2D());
      for (let i = 0; i < NV; ++i)
        for (let k = T.off[i]; k + 1 < T.off[i + 1]; ++k) {
          if (T.x[k] == null || T.x[k + 1] == null) continue;
          const p = paths[speedBin(T.v[k + 1] != null ? T.v[k + 1] : T.v[k])];
          p.moveTo(T.x[k], T.y[k]); p.lineTo(T.x[k + 1], T.y[k + 1]);
        }
      paths.forEach((p, b) => { c.strokeStyle = binColor(b); c.stroke(p); });
    }
    c.globalAlpha = 1;
  }
  function tracePath(c, a, b) {
    let pen = false;
    for (let k = a; k < b; ++k) {
      if (T.x[k] == null) { pen = false; continue; }
      if (pen) c.lineTo(T.x[k], T.y[k]); else { c.moveTo(T.x[k], T.y[k]); pen = true; }
    }
  }
  function tracePoints(c, xs, ys, a, b) {
    let pen = false;
    for (let k = a; k < b; ++k) {
      if (xs[k] == null) { pen = false; continue; }
      if (pen) c.lineTo(xs[k], ys[k]); else { c.moveTo(xs[k], ys[k]); pen = true; }
    }
  }
  /** Position and heading of vehicle i at frame f, interpolated between its kept rows, or null. */
  function positionAt(i, f) {
    if (f < V.f0[i] || f > V.f1[i]) return null;
    const a = T.off[i], b = T.off[i + 1];
    let lo = a, hi = b - 1;
    while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (T.f[mid] <= f) lo = mid; else hi = mid - 1; }
    const k = lo, k2 = Math.min(k + 1, b - 1);
    if (T.x[k] == null) return null;
    let x = T.x[k], y = T.y[k];
    if (k2 !== k && T.x[k2] != null && T.f[k2] > T.f[k]) {
      const u = (f - T.f[k]) / (T.f[k2] - T.f[k]);
      x += u * (T.x[k2] - T.x[k]); y += u * (T.y[k2] - T.y[k]);
    }
    // heading from the nearest kept segment with some length
    let hx = 0, hy = 0;
    for (let j = Math.max(a, k - 1); j < Math.min(b - 1, k + 2) && hx === 0 && hy === 0; ++j)
      if (T.x[j] != null && T.x[j + 1] != null) { hx = T.x[j + 1] - T.x[j]; hy = T.y[j + 1] - T.y[j]; }
    return { x, y, h: Math.atan2(hy, hx) };
  }
  // vehicles active per bucket of frames, so a frame's vehicles are found without a scan of all
  const BUCKET = 256;
  const buckets = [];
  for (let i = 0; i < NV; ++i)
    for (let b = Math.floor((V.f0[i] - M.first_frame) / BUCKET); b <= Math.floor((V.f1[i] - M.first_frame) / BUCKET); ++b) (buckets[b] = buckets[b] || []).push(i);
  function activeAt(f) {
    const out = [];
    for (const i of buckets[Math.floor((f - M.first_frame) / BUCKET)] || []) if (V.f0[i] <= f && f <= V.f1[i]) out.push(i);
    return out;
  }
  let drawn = [];  // vehicles drawn at the current frame: {id, x, y} in CSS px (for the tests)
  function drawFrame() {
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(layer, 0, 0);
    ctx.setTransform(dpr * view.s, 0, 0, dpr * view.s, dpr * view.tx, dpr * view.ty);
    if (selected >= 0) {
      const i = selected;
      ctx.lineWidth = 4 / view.s;
      ctx.strokeStyle = '#ffffff';
      ctx.beginPath(); tracePath(ctx, T.off[i], T.off[i + 1]); ctx.stroke();
      ctx.lineWidth = 2.2 / view.s;
      ctx.strokeStyle = '#111';
      ctx.beginPath(); tracePath(ctx, T.off[i], T.off[i + 1]); ctx.stroke();
      if (rawChk.checked && DATA.raw) {
        const R = DATA.raw;
        ctx.lineWidth = 1.5 / view.s;
        ctx.strokeStyle = '#ff3bd4';
        ctx.beginPath(); tracePoints(ctx, R.x, R.y, R.off[i], R.off[i + 1]); ctx.stroke();
        ctx.strokeStyle = '#3bffe8';  // stabilised: the dataset's own path
        ctx.beginPath(); tracePath(ctx, T.off[i], T.off[i + 1]); ctx.stroke();
      }
      for (const lc of V.lanes[i]) {
        const p = positionAt(i, lc[0]);
        if (!p) continue;
        ctx.fillStyle = '#ffd400';
        ctx.beginPath(); ctx.arc(p.x, p.y, 5 / view.s, 0, 2 * Math.PI); ctx.fill();
      }
    }
    if (hovered >= 0 && hovered !== selected) {
      ctx.lineWidth = 3 / view.s;
      ctx.strokeStyle = 'rgba(255,255,255,0.9)';
      ctx.beginPath(); tracePath(ctx, T.off[hovered], T.off[hovered + 1]); ctx.stroke();
    }
    drawn = [];
    for (const i of activeAt(frame)) {
      const p = positionAt(i, frame);
      if (!p) continue;
      const L = Math.max(V.len[i] || 4.5, 1) / mPerPx, W = Math.max(V.wid[i] || 1.9, 0.6) / mPerPx;
      ctx.save();
      ctx.translate(p.x, p.y); ctx.rotate(p.h);
      ctx.fillStyle = colorBy === 'class' ? classColor(V.cls[i]) : binColor(speedBin(speedAt(i, frame)));
      ctx.strokeStyle = i === selected ? '#fff' : '#000';
      ctx.lineWidth = (i === selected ? 3 : 1) / view.s;
      ctx.fillRect(-L / 2, -W / 2, L, W);
      ctx.strokeRect(-L / 2, -W / 2, L, W);
      ctx.restore();
      const [sx, sy] = toScreen(p.x, p.y);
      drawn.push({ id: V.id[i], x: sx, y: sy });
    }
  }
  function speedAt(i, f) {
    const a = T.off[i], b = T.off[i + 1];
    let k = a;
    while (k + 1 < b && T.f[k + 1] <= f) ++k;
    return T.v[k];
  }
  function redraw(layerToo) { if (layerToo) drawLayer(); drawFrame(); }

  function updateLegend() {
    legend.textContent = '';
    if (colorBy === 'class') {
      const seen = [...new Set(V.cls)].sort((a, b) => a - b);
      for (const c of seen) legend.append(el('span', {}, el('span', { class: 'swatch', style: 'background:' + classColor(c) }), className(c)));
    } else {
      const grad = SPEED_STOPS.map(([s, c]) => `rgb(${c.join(',')}) ${s / SPEED_MAX * 100}%`).join(',');
      legend.append(el('span', {}, '0 ', el('span', { class: 'speedbar', style: `background:linear-gradient(90deg,${grad})` }), ` ${SPEED_MAX} km/h`));
    }
    if (rawChk.checked && DATA.raw) legend.append(el('span', {}, el('span', { class: 'swatch', style: 'background:#ff3bd4' }), 'raw (unstabilised)'),
      el('span', {}, el('span', { class: 'swatch', style: 'background:#3bffe8' }), 'stabilised'));
    legend.append(el('span', {}, el('span', { class: 'swatch', style: 'background:#ffd400;height:8px;width:8px;border-radius:4px' }), 'lane change'));
  }

  // interaction: pan, zoom, hover, click
  let drag = null;
  canvas.addEventListener('mousedown', (e) => { drag = { x: e.clientX, y: e.clientY, tx: view.tx, ty: view.ty, moved: false }; wrap.classList.add('dragging'); });
  window.addEventListener('mouseup', (e) => {
    if (!drag) return;
    const wasMoved = drag.moved;
    drag = null; wrap.classList.remove('dragging');
    if (!wasMoved && e.target === canvas) {
      const r = canvas.getBoundingClientRect();
      const i = pick(e.clientX - r.left, e.clientY - r.top);
      if (i >= 0) select(i, { from: 'map' });
    }
  });
  canvas.addEventListener('mousemove', (e) => {
    const r = canvas.getBoundingClientRect();
    const sx = e.clientX - r.left, sy = e.clientY - r.top;
    if (drag) {
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      if (Math.abs(dx) + Math.abs(dy) > 3) drag.moved = true;
      if (drag.moved) { view.tx = drag.tx + dx; view.ty = drag.ty + dy; redraw(true); }
      return;
    }
    const i = pick(sx, sy);
    if (i !== hovered) { hovered = i; drawFrame(); }
    if (i >= 0) {
      tip.style.display = 'block';
      tip.style.left = Math.min(sx + 14, wrap.clientWidth - 220) + 'px';
      tip.style.top = sy + 12 + 'px';
      tip.textContent = `ID ${V.id[i]} · ${className(V.cls[i])} · ${fmt(V.len[i], 2)} × ${fmt(V.wid[i], 2)} m · mean ${fmt(V.vmean[i], 2)} km/h`;
    } else tip.style.display = 'none';
  });
  canvas.addEventListener('mouseleave', () => { tip.style.display = 'none'; if (hovered >= 0) { hovered = -1; drawFrame(); } });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    const r = canvas.getBoundingClientRect();
    const sx = e.clientX - r.left, sy = e.clientY - r.top;
    const [ox, oy] = toOrtho(sx, sy);
    view.s *= Math.exp(-e.deltaY * 0.0015);
    view.tx = sx - ox * view.s; view.ty = sy - oy * view.s;
    redraw(true);
  }, { passive: false });
  colorSel.addEventListener('change', () => { colorBy = colorSel.value; updateLegend(); redraw(true); });
  dimChk.addEventListener('change', () => redraw(true));
  rawChk.addEventListener('change', () => { updateLegend(); drawFrame(); });
  window.addEventListener('resize', () => { resize(); fitView(); redraw(true); });

  // ---------------------------------------------------------------- time slider
  const timeListeners = [];
  function setFrame(f, opts) {
    f = Math.max(M.first_frame, Math.min(M.last_frame, Math.round(f)));
    frame = f;
    if (Number(slider.value) !== f) slider.value = f;
    frameLabel.textContent = `frame ${f} · t = ${fmt(f / FPS, 2)} s · ${activeAt(f).length} vehicles`;
    drawFrame();
    for (const fn of timeListeners) fn(f, opts || {});
  }
  slider.addEventListener('input', () => setFrame(Number(slider.value), { from: 'slider' }));
  let playing = false, lastT = 0, acc = 0;
  function tick(t) {
    if (!playing) return;
    if (lastT) acc += (t - lastT) / 1000 * FPS * Number(speedSel.value);
    lastT = t;
    if (acc >= 1) {
      const step = Math.floor(acc); acc -= step;
      if (frame + step > M.last_frame) { setFrame(M.first_frame); } else setFrame(frame + step);
    }
    requestAnimationFrame(tick);
  }
  playBtn.addEventListener('click', () => {
    playing = !playing;
    playBtn.textContent = playing ? '⏸ pause' : '▶ play';
    lastT = 0; acc = 0;
    if (playing) requestAnimationFrame(tick);
  });

  // ---------------------------------------------------------------- vehicle panel
  const syncKey = uPlot.sync('geotrack-time');
  let profilePlots = [];
  const cursorPlugin = (getFrame) => ({
    hooks: {
      draw: [(u) => {
        const x = u.valToPos(getFrame() / FPS, 'x', true);
        if (!isFinite(x)) return;
        const c = u.ctx;
        c.save(); c.strokeStyle = '#d00'; c.lineWidth = 1.5 * devicePixelRatio;
        c.beginPath(); c.moveTo(x, u.bbox.top); c.lineTo(x, u.bbox.top + u.bbox.height); c.stroke(); c.restore();
      }],
    },
  });
  function vehicleRows(i) {
    const a = T.off[i], b = T.off[i + 1];
    return { t: T.f.slice(a, b).map((f) => f / FPS), f: T.f.slice(a, b), v: T.v.slice(a, b), a: T.a.slice(a, b) };
  }
  function renderVehicle() {
    for (const p of profilePlots) p.destroy();
    profilePlots = [];
    vehPanel.textContent = '';
    if (selected < 0) {
      vehPanel.append(el('h2', { text: 'Vehicle' }), el('p', { class: 'hint', text: 'Click a trajectory on the map, a line of a space-time diagram or a finding to see its vehicle.' }));
      return;
    }
    const i = selected;
    const field = (k, label, value) => [el('dt', { text: label }), el('dd', { 'data-field': k, text: value })];
    const lanes = V.lanes[i];
    vehPanel.append(el('h2', {}, 'Vehicle ', el('span', { 'data-field': 'id', text: String(V.id[i]) })),
      el('dl', {}, ...field('class', 'class', className(V.cls[i])), ...field('length', 'length (m)', fmt(V.len[i], 2)),
        ...field('width', 'width (m)', fmt(V.wid[i], 2)), ...field('mean_speed', 'mean speed (km/h)', fmt(V.vmean[i], 2)),
        ...field('max_speed', 'max speed (km/h)', fmt(V.vmax[i], 2)), ...field('max_accel', 'max |acceleration| (m/s²)', fmt(V.amax[i], 2)),
        ...field('frames', 'frames', `${V.f0[i]}–${V.f1[i]}`), ...field('rows', 'CSV rows', String(V.rows[i])),
        ...field('distance', 'path length (m)', fmt(V.dist[i], 1)), ...field('lane_changes', 'lane changes', String(lanes.length))));
    vehPanel.append(el('div', { class: 'toolbar' }, el('button', { text: 'go to its first frame', onclick: () => setFrame(V.f0[i]) }),
      el('button', { text: 'clear selection', onclick: () => select(-1) })));
    const R = vehicleRows(i);
    const w = Math.max(300, vehPanel.clientWidth - 20);
    const mk = (label, unit, ys, color) => {
      const div = el('div', { class: 'profile', 'data-series': label });
      vehPanel.append(div);
      const u = new uPlot({
        width: w, height: 150, title: `${label} (${unit})`,
        cursor: { sync: { key: syncKey.key } },
        scales: { x: { time: false } },
        axes: [{ label: 'time (s)' }, { size: 50 }],
        series: [{ label: 't (s)', value: (u, v) => fmt(v, 2) }, { label: `${label} (${unit})`, stroke: color, width: 1.5, spanGaps: false, value: (u, v) => fmt(v, 2) }],
        plugins: [cursorPlugin(() => frame)],
      }, [R.t, ys], div);
      u.over.addEventListener('click', () => { if (u.cursor.idx != null) setFrame(R.f[u.cursor.idx], { from: 'profile' }); });
      profilePlots.push(u);
    };
    mk('speed', 'km/h', R.v, '#2f7fd0');
    mk('acceleration', 'm/s²', R.a, '#d62728');
    if (lanes.length) {
      const tb = el('tbody');
      for (const [f, s0, l0, s1, l1] of lanes)
        tb.append(el('tr', {}, el('td', {}, el('a', { class: 'link', text: String(f), onclick: () => setFrame(f) })), el('td', { text: `${s0} / ${l0}` }), el('td', { text: `${s1} / ${l1}` })));
      vehPanel.append(el('h2', { text: 'Lane changes' }), el('table', { id: 'lane-changes' }, el('thead', {}, el('tr', {}, el('th', { text: 'frame' }), el('th', { text: 'from section / lane' }), el('th', { text: 'to' }))), tb));
    } else {
      vehPanel.append(el('p', { class: 'hint', text: M.has_road ? 'No lane change.' : 'No road sections in the CSV (georeference --segmentation): no lanes.' }));
    }
    if (DATA.raw) {
      const R2 = DATA.raw;
      vehPanel.append(el('p', { class: 'hint', text: `Raw path (magenta): the unstabilised box centres of the track file, ${R2.off[i + 1] - R2.off[i]} points, mapped to the orthophoto by the reference → orthophoto homography as if the drone had not moved; stabilised (cyan): the dataset's path (the stabilised centres through the same homography).` }));
    }
  }
  function select(i, opts) {
    selected = i;
    renderVehicle();
    drawFrame();
    for (const fn of selectListeners) fn(i, opts || {});
  }
  const selectListeners = [];
  timeListeners.push(() => { for (const p of profilePlots) p.redraw(false, false); });

  // ---------------------------------------------------------------- space-time diagrams
  const stDiv = addTab('st', 'Space-time diagrams');
  const stCanvases = [];
  (function buildST() {
    const sections = [...new Set(DATA.st.map((d) => d.section))];
    const secSel = el('select', { id: 'st-section' }, ...sections.map((s) => el('option', { value: s, text: s ? 'section ' + s : 'all vehicles' })));
    stDiv.append(el('h2', { text: 'Space-time diagrams per lane (paper Fig. st_diagram): distance along the section vs time, coloured by speed; click a line for its vehicle' }),
      el('div', { class: 'toolbar' }, el('label', {}, 'road section ', secSel), el('span', { class: 'hint', text: `rows kept within ${M.tolerances.st_m} m` })));
    const holder = el('div', { id: 'st-lanes' });
    stDiv.append(holder);
    const tipST = el('div', { class: 'tooltip' });
    stDiv.style.position = 'relative';
    stDiv.append(tipST);
    const render = () => {
      holder.textContent = '';
      stCanvases.length = 0;
      for (const d of DATA.st.filter((x) => x.section === secSel.value)) {
        const cv = el('canvas', { 'data-lane': d.name });
        const box = el('div', { class: 'st-lane' }, cv, el('span', { class: 'name', text: d.name }));
        holder.append(box);
        stCanvases.push({ d, cv });
      }
      drawST(true);
    };
    secSel.addEventListener('change', render);
    views.st.shown = render;
    const t0 = M.first_frame / FPS, t1 = (M.last_frame + 1) / FPS;
    const pad = { l: 50, r: 10, t: 6, b: 22 };
    function drawST(full) {
      for (const item of stCanvases) {
        const { d, cv } = item;
        const w = cv.clientWidth || 800, h = cv.clientHeight || 170;
        let smax = 1;
        for (const s of d.s) if (s != null && s > smax) smax = s;
        const X = (t) => pad.l + (t - t0) / (t1 - t0) * (w - pad.l - pad.r);
        const Y = (s) => h - pad.b - s / smax * (h - pad.t - pad.b);
        if (full || !item.cache || item.cache.width !== Math.round(w * dpr)) {
          // the lines, drawn once per selection into an off-screen canvas (one path per speed bin)
          const cache = item.cache || document.createElement('canvas');
          cache.width = Math.round(w * dpr); cache.height = Math.round(h * dpr);
          const c = cache.getContext('2d');
          c.setTransform(dpr, 0, 0, dpr, 0, 0);
          c.fillStyle = '#fff'; c.fillRect(0, 0, w, h);
          c.strokeStyle = '#ccc'; c.lineWidth = 1; c.font = '10px sans-serif'; c.fillStyle = '#555';
          c.strokeRect(pad.l, pad.t, w - pad.l - pad.r, h - pad.t - pad.b);
          for (let k = 0; k <= 5; ++k) {
            const t = t0 + k / 5 * (t1 - t0);
            c.fillText(fmt(t, t1 - t0 < 30 ? 1 : 0) + ' s', X(t) - 10, h - 6);
            const s = k / 5 * smax;
            c.fillText(fmt(s, 0) + ' m', 4, Y(s) + 3);
          }
          const segs = [], paths = [];
          for (let b = 0; b <= SPEED_BINS; ++b) paths.push(new Path2D());
          const mine = new Path2D();
          for (let p = 0; p < d.veh.length; ++p) {
            const vi = d.veh[p];
            for (let k = d.off[p]; k + 1 < d.off[p + 1]; ++k) {
              if (d.s[k] == null || d.s[k + 1] == null) continue;
              const x0 = X(d.t[k]), y0 = Y(d.s[k]), x1 = X(d.t[k + 1]), y1 = Y(d.s[k + 1]);
              const path = vi === selected ? mine : paths[speedBin(d.v[k + 1])];
              path.moveTo(x0, y0); path.lineTo(x1, y1);
              segs.push([x0, y0, x1, y1, vi]);
            }
          }
          c.lineWidth = 1.3;
          paths.forEach((p, b) => { c.strokeStyle = binColor(b); c.stroke(p); });
          c.lineWidth = 3; c.strokeStyle = '#000'; c.stroke(mine);
          item.cache = cache;
          item.segs = segs;
          item.index = null;
          if (segs.length) {
            const ix = new Flatbush(segs.length);
            for (const [x0, y0, x1, y1] of segs) ix.add(Math.min(x0, x1), Math.min(y0, y1), Math.max(x0, x1), Math.max(y0, y1));
            ix.finish();
            item.index = ix;
          }
        }
        if (cv.width !== item.cache.width || cv.height !== item.cache.height) { cv.width = item.cache.width; cv.height = item.cache.height; }
        const c = cv.getContext('2d');
        c.setTransform(1, 0, 0, 1, 0, 0);
        c.drawImage(item.cache, 0, 0);
        c.setTransform(dpr, 0, 0, dpr, 0, 0);
        const xf = X(frame / FPS);
        c.strokeStyle = '#d00'; c.lineWidth = 1.5;
        c.beginPath(); c.moveTo(xf, pad.t); c.lineTo(xf, h - pad.b); c.stroke();
        item.X = X; item.Y = Y;
        /** Vehicle indices whose line passes within r px of canvas point (mx, my). */
        item.pickAll = (mx, my, r) => {
          const out = new Set();
          if (!item.index) return [];
          for (const j of item.index.search(mx - r, my - r, mx + r, my + r)) {
            const [x0, y0, x1, y1, vi] = item.segs[j];
            const dx = x1 - x0, dy = y1 - y0, L = dx * dx + dy * dy;
            const u = L > 0 ? Math.max(0, Math.min(1, ((mx - x0) * dx + (my - y0) * dy) / L)) : 0;
            if (Math.hypot(mx - x0 - u * dx, my - y0 - u * dy) <= r) out.add(vi);
          }
          return [...out];
        };
        if (!item.bound) {
          item.bound = true;
          const hit = (e) => {
            const r = cv.getBoundingClientRect();
            const mx = e.clientX - r.left, my = e.clientY - r.top;
            if (!item.index) return -1;
            let best = -1, bd = 6;
            for (const j of item.index.search(mx - 6, my - 6, mx + 6, my + 6)) {
              const [x0, y0, x1, y1, vi] = item.segs[j];
              const dx = x1 - x0, dy = y1 - y0, L = dx * dx + dy * dy;
              const u = L > 0 ? Math.max(0, Math.min(1, ((mx - x0) * dx + (my - y0) * dy) / L)) : 0;
              const dd = Math.hypot(mx - x0 - u * dx, my - y0 - u * dy);
              if (dd < bd) { bd = dd; best = vi; }
            }
            return best;
          };
          cv.addEventListener('mousemove', (e) => {
            const vi = hit(e);
            if (vi < 0) { tipST.style.display = 'none'; return; }
            const r = stDiv.getBoundingClientRect();
            tipST.style.display = 'block';
            tipST.style.left = e.clientX - r.left + 12 + 'px';
            tipST.style.top = e.clientY - r.top + 12 + 'px';
            tipST.textContent = `ID ${V.id[vi]} · ${className(V.cls[vi])} · mean ${fmt(V.vmean[vi], 2)} km/h`;
          });
          cv.addEventListener('mouseleave', () => { tipST.style.display = 'none'; });
          cv.addEventListener('click', (e) => {
            const vi = hit(e);
            if (vi < 0) return;
            const r = cv.getBoundingClientRect();
            const t = t0 + (e.clientX - r.left - pad.l) / (cv.clientWidth - pad.l - pad.r) * (t1 - t0);
            select(vi, { from: 'st' });
            setFrame(Math.max(V.f0[vi], Math.min(V.f1[vi], Math.round(t * FPS))), { from: 'st' });
          });
        }
      }
    }
    api.drawST = drawST;
    selectListeners.push(() => { if (api.tab === 'st') drawST(true); else for (const it of stCanvases) it.cache = null; });
    timeListeners.push(() => { if (api.tab === 'st') drawST(false); });
    api.stItems = stCanvases;
  })();

  // ---------------------------------------------------------------- registration quality
  const regDiv = addTab('reg', 'Registration');
  let regPlot = null, regHighlight = null;
  (function buildReg() {
    const Rg = DATA.reg;
    if (!Rg) { regDiv.append(el('h2', { text: 'Registration quality' }), el('p', { class: 'hint', text: 'No _vid_transf.txt or _registration.csv in the run folder.' })); return; }
    const failed = Rg.frame.map((f, k) => {
      const s = Rg.status[k];
      const name = s == null ? null : Rg.status_names[s];
      return name && name !== 'ok' && name !== 'reference' ? (Rg.corner_px[k] != null ? Rg.corner_px[k] : 0) : null;
    });
    const nFail = failed.filter((x) => x != null).length;
    const fbCount = {};
    Rg.fallback.forEach((b) => { if (b != null) { const n = Rg.fallback_names[b]; fbCount[n] = (fbCount[n] || 0) + 1; } });
    let cmax = 0;
    for (const x of Rg.corner_px) if (x != null && x > cmax) cmax = x;
    regDiv.append(el('h2', { text: 'Registration quality over the video' }),
      el('p', { id: 'reg-summary', text: `${Rg.frame.length} frames from ${Rg.source}; ${nFail} not registered; fallbacks: ${Object.entries(fbCount).map(([k, v]) => k + ' ' + v).join(', ') || 'not recorded'}; ` +
        `corner displacement to the reference (mean of the frame's 4 corners mapped by ref_from_cur): max ${fmt(cmax, 1)} px. Click the plot to move the time slider.` }));
    const div = el('div', { id: 'reg-plot' });
    regDiv.append(div);
    const series = [{ label: 'frame' },
      { label: 'corner displacement (px)', stroke: '#2f7fd0', width: 1.3, scale: 'px', value: (u, v) => fmt(v, 2) }];
    const cols = [Rg.frame, Rg.corner_px];
    if (Rg.has_log) {
      series.push({ label: 'inliers', stroke: '#2ca02c', width: 1.2, scale: 'n', value: (u, v) => fmt(v, 0) },
        { label: 'good matches', stroke: '#9aa', width: 1, scale: 'n', value: (u, v) => fmt(v, 0) },
        { label: 'not registered', stroke: '#d00', width: 0, scale: 'px', points: { show: true, size: 7, fill: '#d00' }, paths: () => null, value: (u, v) => (v == null ? '' : 'yes') });
      cols.push(Rg.inliers, Rg.matches, failed);
    }
    const make = () => {
      if (regPlot) return;
      regPlot = new uPlot({
        width: Math.max(600, regDiv.clientWidth - 30), height: 300,
        scales: { x: { time: false } },
        axes: [{ label: 'frame' }, { scale: 'px', label: 'px', size: 55 }, ...(Rg.has_log ? [{ scale: 'n', side: 1, label: 'count', grid: { show: false }, size: 60 }] : [])],
        series,
        plugins: [{ hooks: { draw: [(u) => {
          const c = u.ctx;
          if (regHighlight) {
            const a = u.valToPos(regHighlight[0] - 0.5, 'x', true), b = u.valToPos(regHighlight[1] + 0.5, 'x', true);
            c.save(); c.fillStyle = 'rgba(255,160,0,0.25)'; c.fillRect(a, u.bbox.top, Math.max(2, b - a), u.bbox.height); c.restore();
          }
          const x = u.valToPos(frame, 'x', true);
          c.save(); c.strokeStyle = '#d00'; c.lineWidth = 1.5 * devicePixelRatio;
          c.beginPath(); c.moveTo(x, u.bbox.top); c.lineTo(x, u.bbox.top + u.bbox.height); c.stroke(); c.restore();
        }] } }],
      }, cols, div);
      regPlot.over.addEventListener('click', () => { if (regPlot.cursor.idx != null) setFrame(Rg.frame[regPlot.cursor.idx], { from: 'registration' }); });
    };
    views.reg.shown = () => { make(); regPlot.redraw(false, false); };
    timeListeners.push(() => { if (regPlot && api.tab === 'reg') regPlot.redraw(false, false); });
  })();

  // ---------------------------------------------------------------- flight log
  const logDiv = addTab('log', 'Flight log');
  let logPlots = [], logHighlight = null;
  (function buildLog() {
    const L = DATA.log;
    if (!L) { logDiv.append(el('h2', { text: 'Flight log' }), el('p', { class: 'hint', text: 'No flight log found (give --flight-log; batch uses <stem>.csv beside the video, geo-trax <stem>_flightlog.csv).' })); return; }
    const altMed = (() => { const a = L.alt_m.filter((x) => x != null).sort((p, q) => p - q); return a.length ? a[a.length >> 1] : 0; })();
    const dalt = L.alt_m.map((x) => (x == null ? null : x - altMed));
    const groups = [
      ['hover stability', [['distance from the median position (m)', L.offset_m, '#2f7fd0', 'm'], ['altitude − median (m)', dalt, '#d62728', 'm']]],
      ['exposure', [['ISO', L.iso, '#2ca02c', 'iso'], ['shutter (ms)', L.shutter_ms, '#f08c1a', 'ms']]],
      ['colour and zoom', [['colour temperature (K)', L.ct_k, '#9467bd', 'k'], ['focal length (mm)', L.focal_mm, '#8c564b', 'mm']]],
      ['timestamps', [['interval to the previous record (ms)', L.dt_ms, '#444', 'ms']]],
    ];
    logDiv.append(el('h2', { text: `Flight log ${L.file}: hover stability, camera-parameter changes, timestamp gaps (check-log's findings are in Findings)` }));
    const holder = el('div', { id: 'log-plots' });
    logDiv.append(holder);
    const make = () => {
      if (logPlots.length) return;
      for (const [title, ser] of groups) {
        const div = el('div', { 'data-group': title });
        holder.append(div);
        const scales = [...new Set(ser.map((s) => s[3]))];
        const u = new uPlot({
          width: Math.max(600, logDiv.clientWidth - 30), height: 160, title,
          scales: { x: { time: false } },
          axes: [{ label: 'frame' }, ...scales.map((sc, k) => ({ scale: sc, side: k ? 1 : 3, size: 60, grid: { show: k === 0 } }))],
          series: [{ label: 'frame' }, ...ser.map(([label, , color, sc]) => ({ label, stroke: color, width: 1.3, scale: sc, value: (u, v) => fmt(v, 2) }))],
          plugins: [{ hooks: { draw: [(u) => {
            const c = u.ctx;
            if (logHighlight) {
              const a = u.valToPos(logHighlight[0] - 0.5, 'x', true), b = u.valToPos(logHighlight[1] + 0.5, 'x', true);
              c.save(); c.fillStyle = 'rgba(255,160,0,0.25)'; c.fillRect(a, u.bbox.top, Math.max(2, b - a), u.bbox.height); c.restore();
            }
            const x = u.valToPos(frame, 'x', true);
            c.save(); c.strokeStyle = '#d00'; c.lineWidth = 1.5 * devicePixelRatio;
            c.beginPath(); c.moveTo(x, u.bbox.top); c.lineTo(x, u.bbox.top + u.bbox.height); c.stroke(); c.restore();
          }] } }],
        }, [L.frame, ...ser.map((s) => s[1])], div);
        u.over.addEventListener('click', () => { if (u.cursor.idx != null) setFrame(L.frame[u.cursor.idx], { from: 'log' }); });
        logPlots.push(u);
      }
    };
    views.log.shown = () => { make(); for (const p of logPlots) p.redraw(false, false); };
    timeListeners.push(() => { if (api.tab === 'log') for (const p of logPlots) p.redraw(false, false); });
  })();

  // ---------------------------------------------------------------- findings
  const findDiv = addTab('findings', `Findings (${DATA.findings.length})`);
  (function buildFindings() {
    const ch = DATA.checks;
    findDiv.append(el('h2', { text: 'Findings of check-dataset, check-log and the registration' }),
      el('p', { class: 'hint', text: `check-dataset: run on the CSV; check-log: ${ch['check-log'] ? 'run on the flight log' : 'no flight log'}; registration: ${ch.registration ? 'from the registration log' : 'no registration log'}. A vehicle link selects it; a frame link moves the time slider and marks the frames.` }));
    if (!DATA.findings.length) { findDiv.append(el('p', { id: 'no-findings', text: 'No findings.' })); return; }
    const tb = el('tbody');
    DATA.findings.forEach((f, k) => {
      let where;
      if (f.vehicle_id >= 0) where = el('a', { class: 'link', 'data-finding': k, text: 'vehicle ' + f.vehicle_id, onclick: () => gotoFinding(k) });
      else where = el('a', { class: 'link', 'data-finding': k, text: f.first_frame === f.last_frame ? 'frame ' + f.first_frame : `frames ${f.first_frame}–${f.last_frame}`, onclick: () => gotoFinding(k) });
      tb.append(el('tr', {}, el('td', { class: 'sev-' + f.severity, text: f.severity }), el('td', { text: f.source }), el('td', { text: f.kind }), el('td', {}, where), el('td', { text: f.message })));
    });
    findDiv.append(el('table', { id: 'findings' }, el('thead', {}, el('tr', {}, ...['severity', 'check', 'kind', 'about', 'message'].map((h) => el('th', { text: h })))), tb));
  })();
  function gotoFinding(k) {
    const f = DATA.findings[k];
    if (f.vehicle_id >= 0) {
      const i = idIndex.get(f.vehicle_id);
      if (i !== undefined) { select(i, { from: 'finding' }); setFrame(V.f0[i]); }
      window.scrollTo({ top: 0 });
      return;
    }
    const range = [f.first_frame, f.last_frame];
    if (f.source === 'registration') { regHighlight = range; setFrame(f.first_frame); showTab('reg'); }
    else { logHighlight = range; setFrame(f.first_frame); showTab('log'); }
  }

  // ---------------------------------------------------------------- measures
  const measDiv = addTab('measures', 'Measures');
  let queuePlot = null;
  (function buildMeasures() {
    const Ms = DATA.measures;
    if (!Ms) {
      measDiv.append(el('h2', { text: 'Traffic measures' }), el('p', { class: 'hint', id: 'no-measures', text: 'No measures in the run folder: run geotrack measures ' + M.csv + ' -o <stem>_measures (or give --measures DIR) and write the report again.' }));
      return;
    }
    const S = Ms.summary || {};
    const kv = (rows) => el('table', { class: 'kv' }, el('tbody', {}, ...rows.map(([k, v]) => el('tr', {}, el('td', { text: k }), el('td', { text: v })))));
    const J = S.journeys || {};
    const rows = [
      ['measured by', 'geotrack measures → ' + Ms.dir],
      ['journeys', `${J.complete} complete, ${J.entry_only} seen only entering, ${J.exit_only} only leaving, ${J.no_gate} crossed no gate; ${J.joined_pieces} track pieces joined`],
      ['gates, crossings, stops', `${S.gates} gates, ${S.crossings} crossings, ${S.stops} stops`],
      ['heavy vehicles', fmt(100 * S.heavy_vehicle_share, 1) + ' %'],
    ];
    if (S.peak_hour) rows.push(['peak hour', `from ${fmt(S.peak_hour.start_s, 0)} s: ${S.peak_hour.vehicles} vehicles, peak-hour factor ${fmt(S.peak_hour.peak_hour_factor, 3)}`]);
    if (S.delay) rows.push(['control delay', `${fmt(S.delay.mean_delay_s, 1)} s/veh over ${S.delay.vehicles} vehicles, level of service ${S.delay.los} (${S.delay.control})`]);
    if (S.conflicts) {
      const by = (o) => Object.entries(o || {}).map(([k, v]) => k.replace('_', ' ') + ' ' + v).join(', ');
      rows.push(['conflicts', `${S.conflicts.conflicts} (TTC ≤ ${S.conflicts.ttc_s} s or PET ≤ ${S.conflicts.pet_s} s): ${by(S.conflicts.by_type)}; severity ${by(S.conflicts.by_severity)}`]);
    }
    const G = S.gap_acceptance;
    if (G && G.critical_gap_mean_s != null) rows.push(['gap acceptance', `critical gap ${fmt(G.critical_gap_mean_s, 2)} ± ${fmt(G.critical_gap_mean_se_s, 2)} s over ${G.used} drivers, follow-up ${fmt(G.follow_up_s, 2)} s`]);
    measDiv.append(el('h2', { text: 'Traffic measures of this dataset' }), kv(rows));
    // approaches: queues, signals, capacity, delay
    const A = S.approaches || [];
    if (A.length) {
      const delayOf = {};
      if (S.delay && S.delay.approaches) for (const d of S.delay.approaches) delayOf[d.gate] = d;
      const head = ['approach', 'max queue (veh)', 'p95 back of queue (m)', 'spillback (s)', 'greens', 'cycle (s)', 'saturation flow (veh/h)', 'volume (veh/h)', 'v/c', 'delay (s/veh)', 'LOS'];
      const tb = el('tbody', {}, ...A.map((a) => el('tr', {},
        el('td', { text: a.gate }), el('td', { class: 'num', text: String(a.max_queue_vehicles) }), el('td', { class: 'num', text: fmt(a.p95_back_of_queue_m, 1) }),
        el('td', { class: 'num', text: fmt(a.spillback_s, 0) }), el('td', { class: 'num', text: String(a.greens) }), el('td', { class: 'num', text: fmt(a.cycle_s, 1) }),
        el('td', { class: 'num', text: fmt(a.saturation_flow_vph, 0) }), el('td', { class: 'num', text: fmt(a.volume_vph, 0) }), el('td', { class: 'num', text: fmt(a.v_c, 2) }),
        el('td', { class: 'num', text: delayOf[a.gate] ? fmt(delayOf[a.gate].mean_delay_s, 1) : '–' }), el('td', { text: delayOf[a.gate] ? delayOf[a.gate].los : '–' }))));
      measDiv.append(el('h2', { text: 'Approaches' }), el('table', { id: 'measures-approaches' }, el('thead', {}, el('tr', {}, ...head.map((h, k) => el('th', { class: k ? 'num' : '', text: h })))), tb));
    }
    if (Ms.od) {
      const O = Ms.od;
      measDiv.append(el('h2', { text: 'Origin-destination matrix (vehicles; rows: entry, columns: exit)' }),
        el('table', { id: 'measures-od' }, el('thead', {}, el('tr', {}, el('th', { text: 'entry \\ exit' }), ...O.cols.map((c) => el('th', { class: 'num', text: c })))),
          el('tbody', {}, ...O.rows.map((r, k) => el('tr', {}, el('td', { text: r }), ...O.v[k].map((v) => el('td', { class: 'num', text: String(v) })))))));
    }
    if (Ms.queues && Ms.queues.t.length) {
      const Q = Ms.queues;
      const div = el('div', { id: 'queue-plot' });
      measDiv.append(el('h2', { text: 'Back of queue per approach over time (m); click to move the time slider' }), div);
      const colors = ['#2f7fd0', '#d62728', '#2ca02c', '#f08c1a', '#9467bd', '#8c564b', '#17becf', '#7f7f7f'];
      const make = () => {
        if (queuePlot) return;
        queuePlot = new uPlot({
          width: Math.max(600, measDiv.clientWidth - 30), height: 240,
          scales: { x: { time: false } },
          axes: [{ label: 'time (s)' }, { label: 'back of queue (m)', size: 55 }],
          series: [{ label: 's' }, ...Q.approaches.map((a, k) => ({ label: a, stroke: colors[k % colors.length], width: 1.3, value: (u, v) => fmt(v, 1) }))],
          plugins: [{ hooks: { draw: [(u) => {
            const x = u.valToPos(frame / FPS, 'x', true), c = u.ctx;
            c.save(); c.strokeStyle = '#d00'; c.lineWidth = 1.5 * devicePixelRatio;
            c.beginPath(); c.moveTo(x, u.bbox.top); c.lineTo(x, u.bbox.top + u.bbox.height); c.stroke(); c.restore();
          }] } }],
        }, [Q.t, ...Q.back], div);
        queuePlot.over.addEventListener('click', () => { if (queuePlot.cursor.idx != null) setFrame(Math.round(Q.t[queuePlot.cursor.idx] * FPS), { from: 'measures' }); });
      };
      views.measures.shown = () => { make(); queuePlot.redraw(false, false); };
      timeListeners.push(() => { if (queuePlot && api.tab === 'measures') queuePlot.redraw(false, false); });
    }
    if (Ms.conflicts) {
      const C = Ms.conflicts;
      measDiv.append(el('h2', { text: `Conflicts (${C.length}); a link selects the first vehicle and moves the slider to the conflict` }));
      if (!C.length) { measDiv.append(el('p', { id: 'no-conflicts', text: 'No conflicts at the thresholds used.' })); return; }
      const tb = el('tbody');
      C.forEach(([type, sev, a, b, t, ttc, pet, drac, angle], k) => {
        const go = () => {
          const i = idIndex.get(a);
          if (i !== undefined) select(i, { from: 'measures' });
          setFrame(Math.max(M.first_frame, Math.min(M.last_frame, Math.round(t * FPS))));
          window.scrollTo({ top: 0 });
        };
        tb.append(el('tr', {}, el('td', { class: 'num', text: String(k + 1) }), el('td', { text: type }), el('td', { class: 'sev-' + (sev === 'high' ? 'error' : sev === 'medium' ? 'warning' : 'info'), text: sev }),
          el('td', {}, el('a', { class: 'link', 'data-conflict': k, text: `${a} and ${b}`, onclick: go })), el('td', { class: 'num', text: fmt(t, 2) }),
          el('td', { class: 'num', text: fmt(ttc, 2) }), el('td', { class: 'num', text: fmt(pet, 2) }), el('td', { class: 'num', text: fmt(drac, 1) }), el('td', { class: 'num', text: fmt(angle, 0) })));
      });
      measDiv.append(el('table', { id: 'measures-conflicts' }, el('thead', {}, el('tr', {}, ...['#', 'type', 'severity', 'vehicles', 'time (s)', 'min TTC (s)', 'PET (s)', 'max DRAC (m/s²)', 'angle (°)'].map((h, k) => el('th', { class: k && k < 4 ? '' : 'num', text: h })))), tb));
    }
  })();

  // ---------------------------------------------------------------- provenance
  const provDiv = addTab('prov', 'Provenance');
  (function buildProv() {
    const P = DATA.prov;
    const kv = (rows) => el('table', { class: 'kv' }, el('tbody', {}, ...rows.map(([k, v]) => el('tr', {}, el('td', { text: k }), el('td', {}, v)))));
    provDiv.append(el('h2', { text: 'Provenance' }), kv([
      ['report written by', P.report.generator], ['generated (UTC)', P.report.generated_utc], ['command', P.report.command],
      ['display tolerances', `path ${M.tolerances.path_px} px, speed ${M.tolerances.speed_kmh} km/h, acceleration ${M.tolerances.accel_mps2} m/s², space-time ${M.tolerances.st_m} m`],
      ['background', DATA.bg.kind + (DATA.bg.source ? ' (' + DATA.bg.source + ')' : '')],
    ]));
    provDiv.append(el('h2', { text: 'Inputs of the report' }), el('table', { id: 'prov-inputs' }, el('thead', {}, el('tr', {}, el('th', { text: 'input' }), el('th', { text: 'file' }), el('th', { class: 'num', text: 'bytes' }))),
      el('tbody', {}, ...Object.entries(P.inputs).map(([k, v]) => el('tr', {}, el('td', { text: k }), el('td', { text: v ? v.path : '(none)' }), el('td', { class: 'num', text: v && v.bytes != null ? String(v.bytes) : '' }))))));
    const run = P.run;
    if (run) {
      provDiv.append(el('h2', { text: 'The run (recorded by geotrack batch)' }), kv([
        ['geotrack', run.geotrack || ''], ['started (UTC)', run.started_utc || ''], ['host', run.host || ''],
        ['video', (run.inputs && run.inputs.video) || ''],
      ]));
      if (run.stages) {
        provDiv.append(el('table', { id: 'prov-stages' }, el('thead', {}, el('tr', {}, el('th', { text: 'stage' }), el('th', { class: 'num', text: 'wall time (s)' }), el('th', { text: 'settings' }))),
          el('tbody', {}, ...run.stages.map((s) => el('tr', {}, el('td', { text: s.name }), el('td', { class: 'num', text: s.wall_s != null ? fmt(s.wall_s, 2) : (s.skipped ? 'skipped (done)' : '') }), el('td', { text: s.settings ? Object.entries(s.settings).map(([k, v]) => k + ' ' + v).join(', ') : (s.command || '') }))))));
      }
      if (run.inputs) provDiv.append(el('h2', { text: 'Inputs of the run' }), kv(Object.entries(run.inputs).map(([k, v]) => [k, String(v)])));
      if (run.configuration) provDiv.append(el('h2', { text: 'Effective configuration (' + (run.configuration_file || 'built-in defaults') + ')' }), el('pre', { class: 'config', text: run.configuration }));
    } else {
      provDiv.append(el('p', { class: 'hint', text: 'No <stem>_run.json in the run folder (written by geotrack batch): the run\'s configuration and stage timings are not known.' }));
    }
    const X = P.extract_summary;
    if (X) {
      const ms = X.ms_total || {};
      provDiv.append(el('h2', { text: 'Extraction (extract --summary-json)' }), kv([
        ['frames', `${X.frames} (${X.width}×${X.height} at ${fmt(X.fps, 3)} fps)`], ['wall time', `${fmt(X.wall_s, 2)} s = ${fmt(X.frames_per_s, 1)} frames/s`],
        ['detections / track rows / tracks', `${X.detections} / ${X.track_rows} / ${X.tracks}`], ['registration failures', String(X.registration_failures)],
        ['registration threads', String(X.registration_threads)],
        ['milliseconds per stage (total)', Object.entries(ms).map(([k, v]) => `${k} ${fmt(v, 0)}`).join(', ')],
      ]));
    }
  })();

  // ---------------------------------------------------------------- start
  function start() {
    resize(); fitView(); updateLegend(); drawLayer();
    setFrame(M.first_frame);
    renderVehicle();
    showTab('st');
    api.ready = true;
  }
  // the API the browser test and the measurement use (everything it reads is what the page shows)
  Object.assign(api, {
    data: DATA,
    select: (id) => select(idIndex.has(id) ? idIndex.get(id) : -1),
    selectedId: () => (selected >= 0 ? V.id[selected] : null),
    setFrame: (f) => setFrame(f),
    frame: () => frame,
    drawnVehicles: () => drawn.slice(),
    activeAt: (f) => activeAt(f).map((i) => V.id[i]),
    /** CSS-pixel position (relative to the map canvas) of a point of a vehicle's drawn path, at a
     *  fraction 0..1 of its drawn rows. */
    pathPoint: (id, frac) => {
      const i = idIndex.get(id);
      if (i === undefined) return null;
      const a = T.off[i], b = T.off[i + 1];
      for (let k = a + Math.floor((b - a - 1) * (frac == null ? 0.5 : frac)); k + 1 < b; ++k) if (T.x[k] != null && T.x[k + 1] != null) {
        const [sx, sy] = toScreen((T.x[k] + T.x[k + 1]) / 2, (T.y[k] + T.y[k + 1]) / 2);
        return { x: sx, y: sy };
      }
      return null;
    },
    pick: (x, y) => { const i = pick(x, y); return i >= 0 ? V.id[i] : null; },
    /** IDs of the vehicles whose drawn path passes within r CSS px of a point of the map. */
    pickAll: (x, y, r) => {
      if (!segIndex) return [];
      const [ox, oy] = toOrtho(x, y), ro = r / view.s, out = new Set();
      for (const j of segIndex.search(ox - ro, oy - ro, ox + ro, oy + ro)) if (segDist(ox, oy, segK[j]) <= ro) out.add(V.id[segVeh[j]]);
      return [...out];
    },
    profile: () => (profilePlots.length ? { t: profilePlots[0].data[0], speed: profilePlots[0].data[1], accel: profilePlots[1].data[1] } : null),
    showTab,
    setColorBy: (c) => { colorSel.value = c; colorSel.dispatchEvent(new Event('change')); },
    /** Steps the time slider n frames, drawing each, and returns frames per second of drawing. */
    benchmarkSlider: (n) => new Promise((resolve) => {
      let k = 0;
      const t0 = performance.now();
      const step = () => {
        setFrame(M.first_frame + ((frame - M.first_frame + 1) % (M.last_frame - M.first_frame + 1)));
        if (++k < n) requestAnimationFrame(step);
        else resolve({ frames: n, fps: n / ((performance.now() - t0) / 1000) });
      };
      requestAnimationFrame(step);
    }),
    /** Milliseconds per time-slider step drawn synchronously (the cost behind the frame rate). */
    benchmarkFrames: (n) => {
      const t0 = performance.now();
      for (let k = 0; k < n; ++k) setFrame(M.first_frame + ((frame - M.first_frame + 1) % (M.last_frame - M.first_frame + 1)));
      return (performance.now() - t0) / n;
    },
    /** Milliseconds to redraw the trajectory layer (pan/zoom/colour change). */
    benchmarkLayer: (n) => { const t0 = performance.now(); for (let k = 0; k < n; ++k) drawLayer(); drawFrame(); return (performance.now() - t0) / n; },
  });
  if (BG_URI) {
    bgImg = new Image();
    bgImg.onload = start;
    bgImg.onerror = () => { bgImg = null; console.warn('background image could not be decoded'); start(); };
    bgImg.src = BG_URI;
  } else start();

  // ---------------------------------------------------------------- the batch index
  function batchPage() {
    const main = document.getElementById('main');
    const vids = DATA.videos;
    const done = vids.filter((v) => v.run && v.run.report).length;
    document.getElementById('summary').textContent = `${vids.length} videos, ${done} with a report · ${DATA.meta.generator} · ${DATA.meta.generated_utc}`;
    const cols = [['video', (v) => v.video], ['frames', (v) => v.run && v.run.report ? v.run.report.frames : null], ['duration (s)', (v) => v.run && v.run.report ? v.run.report.duration_s : null],
      ['vehicles', (v) => v.run && v.run.report ? v.run.report.vehicles : null], ['mean speed (km/h)', (v) => v.run && v.run.report ? v.run.report.mean_speed_kmh : null],
      ['registration failures', (v) => v.run && v.run.report ? v.run.report.registration_failures : null],
      ['errors', (v) => v.run && v.run.report ? v.run.report.errors : null], ['warnings', (v) => v.run && v.run.report ? v.run.report.warnings : null]];
    let sortCol = 0, asc = true;
    const panel = el('section', { class: 'panel', style: 'margin:10px' });
    main.append(panel);
    const render = () => {
      panel.textContent = '';
      const sorted = vids.slice().sort((a, b) => {
        const x = cols[sortCol][1](a), y = cols[sortCol][1](b);
        return (x < y ? -1 : x > y ? 1 : 0) * (asc ? 1 : -1);
      });
      panel.append(el('h2', { text: 'Videos of the batch (click a column to sort)' }),
        el('table', { id: 'batch' }, el('thead', {}, el('tr', {}, ...cols.map(([h], k) => el('th', { class: k ? 'num' : '', text: h + (k === sortCol ? (asc ? ' ▲' : ' ▼') : ''), onclick: () => { asc = sortCol === k ? !asc : true; sortCol = k; render(); } })), el('th', { text: 'report' }))),
          el('tbody', {}, ...sorted.map((v) => el('tr', {}, ...cols.map(([, get], k) => {
            const x = get(v);
            return el('td', { class: k ? 'num' : '', text: x == null ? '–' : typeof x === 'number' ? (Number.isInteger(x) ? String(x) : fmt(x, 2)) : x });
          }), el('td', {}, v.report && v.run && v.run.report ? el('a', { href: v.report, text: 'open' }) : 'not processed'))))));
    };
    render();
  }
})();
