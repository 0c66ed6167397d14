// The HDTF editor (§4.6.2): parallel coordinates of the samples and of the volume with the
// classified voxels per group (the server's log-scaled PCP geometry), axes with their 1D
// histograms and a colour bar, reorderable and lockable; brush, tent and Gaussian widgets
// dragged on the axes; a 2D editor per adjacent pair (rectangle, triangle, lasso); the KDE
// HDTF from the samples with its density threshold on a slider. A drawn widget stays
// editable: a click selects it, a drag moves it, its handles (box edges, tent apex and
// feet, Gaussian ±3σ; rectangle corners, triangle and lasso vertices) reshape it,
// Delete/Backspace or "Delete widget" removes it (geometry in widget-edit.ts; Shift+drag
// always draws a new widget). Every edit changes the TF
// JSON here and puts it as the feature "samples" (studio.putFeature), which the projection
// view shares (its switch: HDTF or Gaussian TF).

import { getJson, query, sendJson } from './api';
import {
  AxisShape, AxisWidget, HdtfJson, PairShape, PcpJson, PcpLayout, PcpLayerJson, axisProfile, axisX, binY, logBars,
  pairWidget, shapeHdtf, valueY, yValue,
} from './pcp';
import { onSamples, samples } from './samples';
import * as studio from './studio';
import { Vec2 } from './combined-model';
import {
  AxisHandle, PairHandle, PairWidget, editAxisWidget, editPairWidget, hitAxisWidget, hitPairWidget, pairHandles, tentPeak,
} from './widget-edit';

export const FEATURE = 'samples';
export const HDTF_GROUP = 10;

// The feature the sample-based editors share, and which of their TFs it holds.
export const sampleFeature = {
  mode: 'hdtf' as 'hdtf' | 'gmm',
  gmm: null as unknown,  // the projection view's TF (projection.ts)
  // The share of the selected samples a freshly generated TF classifies (the server's
  // "covered"); reported with the next PUT only, since later edits change it.
  covered: null as number | null,
  async put(tf: unknown): Promise<void> {
    const a = await studio.putFeature(FEATURE, tf);
    const kept = sampleFeature.covered === null ? '' : `, keeps ${Math.round(100 * sampleFeature.covered)}% of the selected samples`;
    sampleFeature.covered = null;
    if (a) studio.status(`feature "${FEATURE}" (${sampleFeature.mode}): ${Object.entries(a.voxels).map(([g, n]) => `group ${g} ${n} vx`).join(', ')}${kept} — classify ${a.times_ms.classify.toFixed(0)} ms, total ${a.times_ms.total.toFixed(0)} ms`);
  },
};

const ed = {
  order: [] as string[],
  locked: new Set<string>(),
  axisWidgets: [] as AxisWidget[],
  pairWidgets: [] as PairWidget[][],  // per pair, added to the group's pair map
  base: null as HdtfJson | null,                      // the KDE HDTF (its order = ed.order)
  volume: null as PcpJson | null,
  samplesPcp: null as PcpJson | null,
  drag: null as { axis: number; y0: number; y1: number } | null,
  selected: null as Selection | null,
  edit: null as EditDrag | null,
  pending: 0,  // edits whose feature PUT has not answered yet (tests wait on 0)
};

type Selection = { kind: 'axis'; index: number } | { kind: 'pair'; pair: number; index: number };
// A drag of a selected widget: its state when the press began, and where (value units).
type EditDrag =
  | { kind: 'axis'; index: number; handle: AxisHandle; start: AxisWidget; v0: number; moved: boolean }
  | { kind: 'pair'; pair: number; index: number; handle: PairHandle; start: PairWidget; p0: Vec2; moved: boolean };

const W = 720, H = 290;
const AXIS_REACH = 30;  // an axis widget's band: this many pixels left of its axis
const HANDLE_PX = 5;    // handle grab tolerance
const layout: PcpLayout = { width: W, height: H, left: 40, right: 70, top: 14, bottom: 18 };
const el = <T extends HTMLElement>(tag: string, props: Partial<T> = {}): T => Object.assign(document.createElement(tag) as T, props);

const pane = el<HTMLDivElement>('div', { id: 'hdtf-editor' });
const controls = el<HTMLDivElement>('div', { className: 'controls' });
const centre = el<HTMLDivElement>('div');
const axisBar = el<HTMLDivElement>('div', { className: 'row', id: 'hdtf-axes' });
const canvas = el<HTMLCanvasElement>('canvas', { id: 'pcp', width: W, height: H, title: 'drag on an axis: a 1D widget · click a widget: select it, drag it: move it, drag its edge or apex: resize · Delete: remove it · Shift+drag: a new widget over others' });
const pairs = el<HTMLDivElement>('div', { className: 'pairs', id: 'hdtf-pairs' });
controls.innerHTML = `
  <div class="row"><b>HDTF</b> group <input id="hdtf-name" value="feature" size="8" /> <input id="hdtf-color" type="color" value="#f24d33" /></div>
  <div class="row"><button id="hdtf-kde" title="KDE HDTF from the samples (§4.3.2)">KDE from samples</button></div>
  <label title="KDE density threshold (fraction of the peak)">threshold <input id="hdtf-threshold" type="range" min="0" max="0.95" step="0.01" value="0.15" /> <output id="hdtf-threshold-out">0.15</output></label>
  <label>axis widget <select id="hdtf-axis-shape"><option>box</option><option>tent</option><option>gaussian</option></select></label>
  <label>pair widget <select id="hdtf-pair-shape"><option value="rectangle">rectangle</option><option value="triangle">triangle</option><option value="polygon">lasso</option></select></label>
  <div class="row"><button id="hdtf-delete-widget" title="remove the selected widget (Delete)" disabled>Delete widget</button> <button id="hdtf-clear">Clear widgets</button></div>
  <div class="row"><button id="hdtf-delete">Delete feature</button></div>
  <div class="row" title="what the PCP shows"><label><input id="hdtf-show-volume" type="checkbox" checked /> volume</label>
    <label><input id="hdtf-show-samples" type="checkbox" checked /> samples</label></div>
  <div id="hdtf-info" class="voxels" style="text-align:left"></div>`;
centre.append(axisBar, canvas);
pane.append(controls, centre, pairs);

const $i = (id: string) => document.getElementById(id) as HTMLInputElement;
const hex = (c: [number, number, number]) => `rgb(${c.map((v) => Math.round(v * 255)).join(',')})`;
const unhex = (s: string): [number, number, number] => [1, 3, 5].map((i) => parseInt(s.slice(i, i + 2), 16) / 255) as [number, number, number];

function ranges(): Record<string, [number, number]> {
  const d = studio.current().dataset!;
  return Object.fromEntries(d.attributes.map((a) => [a.name, [a.min, a.max] as [number, number]]));
}

// ---------------------------------------------------------------- the TF

// The HDTF of the current edits: the KDE maps shaped by the axis widgets, plus the pair
// widgets; without a KDE, pairs without widgets pass everything.
export function currentHdtf(): HdtfJson | null {
  const any = ed.pairWidgets.some((w) => w.length) || ed.axisWidgets.length;
  if (!ed.base && !any) return null;
  const n = ed.order.length;
  const base: HdtfJson = ed.base ?? {
    mvtf_tf: 1, kind: 'hdtf', name: 'hdtf', bins: 256,
    axes: ed.order.map((name) => ({ name, range: ranges()[name] })),
    groups: [{ id: HDTF_GROUP, name: '', color: [1, 0, 0], pairs: Array.from({ length: n - 1 }, () => ({})) }],
  };
  const shaped = shapeHdtf(base, ed.axisWidgets, ed.locked, ranges());
  const g = shaped.groups[0];
  g.name = $i('hdtf-name').value || 'feature';
  g.color = unhex($i('hdtf-color').value);
  g.pairs = g.pairs.map((p, i) => {
    const extra = ed.pairWidgets[i] ?? [];
    if (!p.raster) {
      // Hand-made pair: its widgets, or (none) the axis widgets as a rectangle band.
      if (extra.length) return { widgets: extra };
      const band = [i, i + 1].map((k) => {
        const r = ranges()[ed.order[k]];
        const mine = ed.axisWidgets.filter((w) => w.axis === ed.order[k]);
        return mine.length ? [Math.min(...mine.map((w) => w.lo)), Math.max(...mine.map((w) => w.hi))] : r;
      });
      return ed.axisWidgets.some((w) => w.axis === ed.order[i] || w.axis === ed.order[i + 1])
        ? { widgets: [{ shape: 'rectangle', min: [band[0][0], band[1][0]], max: [band[0][1], band[1][1]], opacity: 1 }] }
        : { all: true };
    }
    return { ...p, widgets: [...((p.widgets as unknown[]) ?? []), ...extra] };
  });
  return shaped;
}

// The latest feature PUT: it answers after every PUT submitted before it (coalescing).
let lastPut: Promise<void> = Promise.resolve();

async function apply(): Promise<void> {
  if (sampleFeature.mode !== 'hdtf') return;
  const tf = currentHdtf();
  ed.pending++;
  try {
    if (tf) await (lastPut = sampleFeature.put(tf));
    else {
      // The last hand-made widget deleted (no KDE): nothing is classified any more. After
      // the PUTs of the drag before it, so that none of them brings the feature back.
      await lastPut;
      if (!currentHdtf() && studio.current().groups?.groups.some((g) => g.feature === FEATURE)) await studio.deleteFeature(FEATURE);
    }
  } finally {
    ed.pending--;
  }
}

const kde = new studio.Coalescer<number, void>(async (threshold) => {
  const a = await sendJson<{ tf: HdtfJson; samples: number; covered: number }>('POST', `${studio.datasetPath()}/samples/kde`, {
    attributes: ed.order, locked: [...ed.locked], threshold, group: { id: HDTF_GROUP, name: $i('hdtf-name').value || 'feature', color: unhex($i('hdtf-color').value) },
  });
  ed.base = a.tf;
  sampleFeature.covered = a.covered;
  drawPcp();  // the info line names the KDE HDTF now, not after the PCP reloads
  sampleFeature.mode = 'hdtf';
  document.dispatchEvent(new Event('mvtf-feature-mode'));
  await apply();
}, (e) => studio.status(`KDE HDTF failed: ${e.message}`, 'error'));

// ---------------------------------------------------------------- PCP drawing

function drawLayer(ctx: CanvasRenderingContext2D, pcp: PcpJson, l: PcpLayerJson, color: string, gain: number): void {
  const n = pcp.axes.length, h = Math.max(1, (H - layout.top - layout.bottom) / pcp.bins);
  ctx.strokeStyle = color;
  ctx.lineWidth = h;
  for (let i = 0; i < l.pair.length; i++) {
    ctx.globalAlpha = Math.min(1, l.intensity[i] * gain);
    ctx.beginPath();
    ctx.moveTo(axisX(layout, l.pair[i], n), binY(layout, l.from[i], pcp.bins));
    ctx.lineTo(axisX(layout, l.pair[i] + 1, n), binY(layout, l.to[i], pcp.bins));
    ctx.stroke();
  }
  ctx.globalAlpha = 1;
}

function drawPcp(): void {
  const ctx = canvas.getContext('2d')!;
  ctx.clearRect(0, 0, W, H);
  const n = ed.order.length;
  if (n < 2) {
    ctx.fillStyle = '#9aa0aa';
    ctx.font = '14px sans-serif';
    ctx.fillText('Parallel coordinates need two or more attributes:', 24, H / 2 - 10);
    ctx.fillText('add derived ones (gradient, local statistics, ...) in the Derive tab.', 24, H / 2 + 12);
    return;
  }
  const r = ranges();
  if (!ed.order.every((name) => r[name])) return;  // between a dataset switch and its 'dataset' event
  const vol = ed.volume;
  // Context, then the samples, then the classified voxels per group on top.
  const showVolume = vol && $i('hdtf-show-volume').checked;
  if (showVolume) for (const l of vol.layers.filter((q) => !q.group)) drawLayer(ctx, vol, l, '#9aa0aa', 0.35);
  if (ed.samplesPcp && $i('hdtf-show-samples').checked)
    for (const l of ed.samplesPcp.layers) drawLayer(ctx, ed.samplesPcp, l, '#ffd91a', 0.5);
  if (showVolume) for (const l of vol.layers.filter((q) => q.group)) drawLayer(ctx, vol, l, hex(l.color), 0.9);
  ed.order.forEach((name, k) => {
    const x = axisX(layout, k, n);
    // Colour bar (value ramp) left of the axis, the log-scaled 1D histogram right of it.
    const grad = ctx.createLinearGradient(0, H - layout.bottom, 0, layout.top);
    grad.addColorStop(0, '#440154'); grad.addColorStop(0.5, '#21918c'); grad.addColorStop(1, '#fde725');
    ctx.fillStyle = grad;
    ctx.fillRect(x - 5, layout.top, 4, H - layout.top - layout.bottom);
    const hist = vol?.axes.find((a) => a.name === name)?.histogram ?? [];
    const bars = logBars(hist);
    ctx.fillStyle = 'rgba(200,200,220,0.55)';
    bars.forEach((b, i) => { const y = binY(layout, i, bars.length); ctx.fillRect(x + 1, y - 0.5, b * 28, Math.max(1, (H - layout.top - layout.bottom) / bars.length)); });
    ctx.strokeStyle = ed.locked.has(name) ? '#777' : '#ddd';
    ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(x, layout.top); ctx.lineTo(x, H - layout.bottom); ctx.stroke();
    ctx.fillStyle = '#ccc'; ctx.font = '10px sans-serif';
    ctx.fillText(r[name][1].toPrecision(3), x + 3, layout.top - 3);
    ctx.fillText(r[name][0].toPrecision(3), x + 3, H - 5);
    // The axis' 1D widgets as their opacity profile; the selected one outlined in white
    // with its handles.
    ed.axisWidgets.forEach((w, wi) => {
      if (w.axis !== name) return;
      const sel = ed.selected?.kind === 'axis' && ed.selected.index === wi;
      const yHi = valueY(layout, w.hi, r[name]), yLo = valueY(layout, w.lo, r[name]);
      ctx.fillStyle = sel ? 'rgba(255,255,255,0.22)' : 'rgba(74,242,161,0.25)';
      ctx.fillRect(x - AXIS_REACH, yHi, AXIS_REACH + 6, yLo - yHi);
      ctx.strokeStyle = sel ? '#fff' : '#4af2a1'; ctx.lineWidth = sel ? 2 : 1.5;
      ctx.beginPath();
      const steps = 64;
      for (let s = 0; s <= steps; s++) {
        const v = w.lo + ((w.hi - w.lo) * s) / steps;
        const px = x - 6 - axisProfile(w, v) * 24, py = valueY(layout, v, r[name]);
        if (s) ctx.lineTo(px, py); else ctx.moveTo(px, py);
      }
      ctx.stroke();
      if (sel) {
        ctx.strokeRect(x - AXIS_REACH, yHi, AXIS_REACH + 6, yLo - yHi);
        ctx.fillStyle = '#fff';
        for (const y of [yLo, yHi]) ctx.fillRect(x - 16, y - 2, 10, 4);
        if (w.shape === 'tent') ctx.fillRect(x - 33, valueY(layout, tentPeak(w), r[name]) - 3, 6, 6);
      }
    });
  });
  document.getElementById('hdtf-info')!.textContent =
    `${samples.latest?.count ?? 0} samples · ${ed.axisWidgets.length} axis widgets · ${ed.base ? 'KDE HDTF' : 'no KDE yet'}${selectionText()}`;
  (document.getElementById('hdtf-delete-widget') as HTMLButtonElement).disabled = !ed.selected;
  if (ed.drag) {
    const x = axisX(layout, ed.drag.axis, n);
    ctx.fillStyle = 'rgba(74,242,161,0.3)';
    ctx.fillRect(x - 8, Math.min(ed.drag.y0, ed.drag.y1), 16, Math.abs(ed.drag.y1 - ed.drag.y0));
  }
  drawPairs();
}

// ---------------------------------------------------------------- pair editors

const P = 118;
let pairDrag: { pair: number; points: [number, number][] } | null = null;

function pairCanvas(i: number): HTMLCanvasElement {
  let c = document.getElementById(`pair-${i}`) as HTMLCanvasElement | null;
  if (c) return c;
  const fig = el<HTMLElement>('figure');
  const cap = el<HTMLElement>('figcaption');
  c = el<HTMLCanvasElement>('canvas', {
    id: `pair-${i}`, width: P, height: P,
    title: 'drag: add a pair widget · click a widget: select it, drag it: move it, drag a corner or vertex: reshape · Delete: remove it · Shift+drag: a new widget over others',
  });
  fig.append(cap, c);
  pairs.append(fig);
  c.onmousedown = (e) => {
    if (e.button !== 0) return;
    const v = pairValue(i, e);
    const widgets = ed.pairWidgets[i] ?? [];
    const hit = e.shiftKey ? null : hitPairWidget(widgets, v, pairToPx(i), HANDLE_PX);
    if (hit) {
      select({ kind: 'pair', pair: i, index: hit.index });
      ed.edit = { kind: 'pair', pair: i, index: hit.index, handle: hit.handle, start: widgets[hit.index], p0: v, moved: false };
      return;
    }
    select(null);
    pairDrag = { pair: i, points: [v] };
  };
  c.onmousemove = (e) => {
    if (pairDrag?.pair === i) { pairDrag.points.push(pairValue(i, e)); drawPairs(); return; }
    if (!ed.edit) c!.style.cursor = cursorOf(e.shiftKey ? undefined : hitPairWidget(ed.pairWidgets[i] ?? [], pairValue(i, e), pairToPx(i), HANDLE_PX)?.handle.kind);
  };
  c.onmouseup = (e) => {
    if (pairDrag?.pair !== i) return;
    pairDrag.points.push(pairValue(i, e));
    const w = pairWidget((document.getElementById('hdtf-pair-shape') as HTMLSelectElement).value as PairShape, pairDrag.points);
    pairDrag = null;
    if (w) {
      (ed.pairWidgets[i] ??= []).push(w as unknown as PairWidget);
      select({ kind: 'pair', pair: i, index: ed.pairWidgets[i].length - 1 });
      sampleFeature.mode = 'hdtf'; document.dispatchEvent(new Event('mvtf-feature-mode')); void apply();
    }
    drawPairs();
  };
  return c;
}

// Pair i's value space (x: axis i, y: axis i + 1) <-> its canvas pixels (y down).
function pairToPx(i: number): (p: Vec2) => Vec2 {
  const r = ranges(), ax = r[ed.order[i]], ay = r[ed.order[i + 1]];
  return (p) => [((p[0] - ax[0]) / (ax[1] - ax[0])) * P, P - ((p[1] - ay[0]) / (ay[1] - ay[0])) * P];
}
function pairValue(i: number, e: MouseEvent): Vec2 {
  const c = document.getElementById(`pair-${i}`)!, b = c.getBoundingClientRect();
  const r = ranges(), ax = r[ed.order[i]], ay = r[ed.order[i + 1]];
  const u = (e.clientX - b.left) / b.width, v = 1 - (e.clientY - b.top) / b.height;
  return [ax[0] + u * (ax[1] - ax[0]), ay[0] + v * (ay[1] - ay[0])];
}

function drawPairs(): void {
  const n = ed.order.length;
  while (pairs.children.length > Math.max(0, n - 1)) pairs.lastChild!.remove();
  for (let i = 0; i + 1 < n; i++) {
    const c = pairCanvas(i);
    (c.previousSibling as HTMLElement).textContent = `${ed.order[i]} × ${ed.order[i + 1]}`;
    const ctx = c.getContext('2d')!;
    ctx.fillStyle = '#0d0f13'; ctx.fillRect(0, 0, P, P);
    const cell = (pcp: PcpJson, l: PcpLayerJson, color: string) => {
      const s = P / pcp.bins;
      ctx.fillStyle = color;
      for (let q = 0; q < l.pair.length; q++) {
        if (l.pair[q] !== i) continue;
        ctx.globalAlpha = Math.min(1, l.intensity[q] * 1.2);
        ctx.fillRect(l.from[q] * s, P - (l.to[q] + 1) * s, Math.ceil(s), Math.ceil(s));
      }
      ctx.globalAlpha = 1;
    };
    if (ed.volume) for (const l of ed.volume.layers) cell(ed.volume, l, l.group ? hex(l.color) : '#8890a0');
    if (ed.samplesPcp) for (const l of ed.samplesPcp.layers) cell(ed.samplesPcp, l, '#ffd91a');
    const toPx = pairToPx(i);
    const outline = (pts: Vec2[]) => { ctx.beginPath(); pts.map(toPx).forEach(([x, y], k) => (k ? ctx.lineTo(x, y) : ctx.moveTo(x, y))); ctx.closePath(); ctx.stroke(); };
    (ed.pairWidgets[i] ?? []).forEach((w, wi) => {
      const sel = ed.selected?.kind === 'pair' && ed.selected.pair === i && ed.selected.index === wi;
      ctx.strokeStyle = sel ? '#fff' : '#4af2a1'; ctx.lineWidth = sel ? 2 : 1.5;
      const pts = pairHandles(w);
      outline(pts);
      if (sel) {
        ctx.fillStyle = '#fff';
        const size = pts.length > 12 ? 2 : 5;  // a lasso's many vertices as dots
        for (const [x, y] of pts.map(toPx)) ctx.fillRect(x - size / 2, y - size / 2, size, size);
      }
    });
    ctx.strokeStyle = '#4af2a1'; ctx.lineWidth = 1.5;
    if (pairDrag?.pair === i) outline(pairDrag.points);
  }
}

// ---------------------------------------------------------------- axes: order, lock, widgets

function buildAxisBar(): void {
  axisBar.innerHTML = '';
  axisBar.style.width = `${W}px`;

  const n = ed.order.length;
  ed.order.forEach((name, k) => {
    const box = el<HTMLSpanElement>('span', { className: 'hdtf-axis' });
    box.style.left = `${axisX(layout, k, n) - 60}px`;
    const left = el<HTMLButtonElement>('button', { textContent: '◀', title: 'move left', disabled: k === 0 });
    const right = el<HTMLButtonElement>('button', { textContent: '▶', title: 'move right', disabled: k === ed.order.length - 1 });
    const lock = el<HTMLInputElement>('input', { type: 'checkbox', checked: ed.locked.has(name), title: 'lock: the axis passes its whole range' });
    lock.dataset.axis = name;
    lock.className = 'hdtf-lock';
    const move = (to: number) => {
      const o = [...ed.order];
      [o[k], o[to]] = [o[to], o[k]];
      ed.order = o;
      ed.pairWidgets = [];
      ed.selected = null;
      buildAxisBar();
      void reload();
      if (ed.base) void kde.submit(Number($i('hdtf-threshold').value));  // the pairs changed: new KDE maps
    };
    left.onclick = () => move(k - 1);
    right.onclick = () => move(k + 1);
    lock.onchange = () => { if (lock.checked) ed.locked.add(name); else ed.locked.delete(name); drawPcp(); void apply(); };
    const label = el<HTMLSpanElement>('span', { textContent: name, title: name });
    box.append(left, label, lock, right);
    axisBar.append(box);
  });
}

// The axis within `reach` pixels of x (-1: none).
function nearestAxis(x: number, reach = 14): number {
  const n = ed.order.length;
  let best = -1, dist = reach;
  for (let k = 0; k < n; k++) { const d = Math.abs(axisX(layout, k, n) - x); if (d < dist) { dist = d; best = k; } }
  return best;
}

function canvasPoint(e: MouseEvent): { x: number; y: number } {
  const b = canvas.getBoundingClientRect();
  return { x: ((e.clientX - b.left) * W) / b.width, y: ((e.clientY - b.top) * H) / b.height };
}

// Value units per canvas pixel on an axis of range r.
const perPixel = (r: [number, number]) => (r[1] - r[0]) / (H - layout.top - layout.bottom);

// The axis widget a press at canvas point p grabs: one on the drawn band (left of its
// axis) of the nearest axis, unless Shift asks for a new widget.
function axisHitAt(p: { x: number; y: number }, shift: boolean): (ReturnType<typeof hitAxisWidget> & { v: number }) | null {
  const k = nearestAxis(p.x, AXIS_REACH + 2);
  if (k < 0 || shift || p.x > axisX(layout, k, ed.order.length) + 8) return null;
  const name = ed.order[k], r = ranges()[name], v = yValue(layout, p.y, r);
  const hit = hitAxisWidget(ed.axisWidgets, name, v, HANDLE_PX * perPixel(r));
  return hit && { ...hit, v };
}
const cursorOf = (h?: AxisHandle | PairHandle['kind']) => (h === 'move' ? 'move' : h === 'lo' || h === 'hi' || h === 'peak' ? 'ns-resize' : h === 'vertex' ? 'pointer' : '');

canvas.onmousedown = (e) => {
  if (e.button !== 0) return;
  const p = canvasPoint(e);
  const hit = axisHitAt(p, e.shiftKey);
  if (hit) {
    select({ kind: 'axis', index: hit.index });
    ed.edit = { kind: 'axis', index: hit.index, handle: hit.handle, start: ed.axisWidgets[hit.index], v0: hit.v, moved: false };
    return;
  }
  // Elsewhere near an axis: draw a new widget.
  select(null);
  const k = nearestAxis(p.x);
  if (k >= 0) ed.drag = { axis: k, y0: p.y, y1: p.y };
};
canvas.onmousemove = (e) => {
  if (ed.drag) { ed.drag.y1 = canvasPoint(e).y; drawPcp(); return; }
  if (!ed.edit) canvas.style.cursor = cursorOf(axisHitAt(canvasPoint(e), e.shiftKey)?.handle);
};
canvas.onmouseup = () => {
  const d = ed.drag;
  ed.drag = null;
  if (!d) return;
  const name = ed.order[d.axis], r = ranges()[name];
  if (Math.abs(d.y1 - d.y0) >= 3) {
    const a = yValue(layout, d.y0, r), b = yValue(layout, d.y1, r);
    ed.axisWidgets.push({ axis: name, shape: (document.getElementById('hdtf-axis-shape') as HTMLSelectElement).value as AxisShape, lo: Math.min(a, b), hi: Math.max(a, b) });
    select({ kind: 'axis', index: ed.axisWidgets.length - 1 });
    sampleFeature.mode = 'hdtf';
    document.dispatchEvent(new Event('mvtf-feature-mode'));
    void apply();
  }
  drawPcp();
};

// Dragging a selected widget (anywhere on the page, like the combined editor's move):
// every step reshapes it from its state at the press and puts the TF, which the feature
// PUT coalesces (the latest TF goes when the previous PUT answers).
window.addEventListener('mousemove', (e) => {
  const d = ed.edit;
  if (!d) return;
  if (d.kind === 'axis') {
    const r = ranges()[d.start.axis];
    const v = yValue(layout, canvasPoint(e).y, r);
    if (v === d.v0 && !d.moved) return;
    ed.axisWidgets[d.index] = editAxisWidget(d.start, d.handle, v - d.v0, r, perPixel(r));
    drawPcp();
  } else {
    const v = pairValue(d.pair, e);
    if (v[0] === d.p0[0] && v[1] === d.p0[1] && !d.moved) return;
    ed.pairWidgets[d.pair][d.index] = editPairWidget(d.start, d.handle, [v[0] - d.p0[0], v[1] - d.p0[1]]);
    drawPairs();
  }
  d.moved = true;
  void apply();
});
window.addEventListener('mouseup', () => { ed.edit = null; });

// ---------------------------------------------------------------- selection

function select(s: Selection | null): void {
  ed.selected = s;
  drawPcp();
}

function selectionText(): string {
  const s = ed.selected;
  if (s?.kind === 'axis') {
    const w = ed.axisWidgets[s.index];
    return w ? ` · selected: ${w.shape} on ${w.axis} [${w.lo.toPrecision(3)}, ${w.hi.toPrecision(3)}]` : '';
  }
  if (s?.kind === 'pair') {
    const w = ed.pairWidgets[s.pair]?.[s.index];
    return w ? ` · selected: ${w.shape === 'polygon' ? 'lasso' : w.shape} on ${ed.order[s.pair]} × ${ed.order[s.pair + 1]}` : '';
  }
  return '';
}

function deleteSelected(): void {
  const s = ed.selected;
  if (!s) return;
  if (s.kind === 'axis') ed.axisWidgets.splice(s.index, 1);
  else ed.pairWidgets[s.pair]?.splice(s.index, 1);
  ed.edit = null;
  select(null);
  void apply();
}

document.addEventListener('keydown', (e) => {
  if (pane.hidden || !ed.selected || e.ctrlKey || e.metaKey || e.altKey) return;
  const t = e.target as HTMLElement | null;
  if (t && (t.isContentEditable || ['INPUT', 'SELECT', 'TEXTAREA'].includes(t.tagName))) return;
  if (e.key === 'Delete' || e.key === 'Backspace') { e.preventDefault(); deleteSelected(); } else if (e.key === 'Escape') select(null);
});

// ---------------------------------------------------------------- data

async function reload(): Promise<void> {
  const st = studio.current();
  if (!st.dataset || pane.hidden) return;
  // Between a dataset switch and its 'dataset' event (which resets the order and reloads),
  // a 'groups' reload would ask for the previous dataset's attributes.
  const names = new Set(st.dataset.attributes.map((a) => a.name));
  if (!ed.order.every((n) => names.has(n))) return;
  if (ed.order.length < 2) {  // nothing to draw lines between; say how to get more axes
    ed.volume = null;
    ed.samplesPcp = null;
    drawPcp();
    return;
  }
  const hasFeature = st.groups?.groups.some((g) => g.feature === FEATURE) ?? false;
  const order = ed.order.join(',');
  const q = query({ order, bins: 64, ...(hasFeature ? { feature: FEATURE } : {}) });
  const [vol, smp] = await Promise.all([
    getJson<PcpJson>(`${studio.datasetPath()}/pcp?${q}`),
    samples.latest?.count ? getJson<{ pcp: PcpJson | null }>(`${studio.datasetPath()}/samples?${query({ order, bins: 64 })}`) : Promise.resolve({ pcp: null }),
  ]);
  // A dataset switch (another MRI to F3) or a reorder while this was in flight: the answer
  // describes axes that are no longer shown ("reading '1'" of an axis that is gone).
  if (studio.current().dataset?.id !== st.dataset.id || ed.order.join(',') !== order) return;
  ed.volume = vol;
  ed.samplesPcp = smp.pcp;
  drawPcp();
}
const reloads = new studio.Coalescer<void, void>(() => reload(), (e) => studio.status(`PCP failed: ${e.message}`, 'error'));

function init(): void {
  (window as unknown as { mvtfHdtf: unknown }).mvtfHdtf = ed;  // for the end-to-end test
  studio.addParamTab('HDTF / PCP', pane, () => void reloads.submit());
  studio.on('dataset', () => {
    const d = studio.current().dataset!;
    ed.order = d.attributes.map((a) => a.name);
    ed.locked = new Set();
    ed.axisWidgets = [];
    ed.pairWidgets = [];
    ed.selected = null;
    ed.edit = null;
    ed.base = null;
    pairs.innerHTML = '';
    buildAxisBar();
    void reloads.submit();
  });
  studio.on('groups', () => void reloads.submit());
  onSamples((s) => { ed.samplesPcp = null; if (s.count) void reloads.submit(); else drawPcp(); });
  $i('hdtf-threshold').oninput = () => {
    document.getElementById('hdtf-threshold-out')!.textContent = $i('hdtf-threshold').value;
    if (ed.base) void kde.submit(Number($i('hdtf-threshold').value));
  };
  document.getElementById('hdtf-kde')!.onclick = () => void kde.submit(Number($i('hdtf-threshold').value));
  document.getElementById('hdtf-clear')!.onclick = () => { ed.axisWidgets = []; ed.pairWidgets = []; ed.selected = null; drawPcp(); void apply(); };
  document.getElementById('hdtf-delete-widget')!.onclick = deleteSelected;
  document.getElementById('hdtf-delete')!.onclick = () => {
    ed.base = null; ed.axisWidgets = []; ed.pairWidgets = []; ed.selected = null;
    void studio.deleteFeature(FEATURE).catch((e) => studio.status(`delete failed: ${(e as Error).message}`, 'error'));
  };
  $i('hdtf-show-volume').onchange = drawPcp;
  $i('hdtf-show-samples').onchange = drawPcp;
  $i('hdtf-name').onchange = () => void apply();
  $i('hdtf-color').onchange = () => void apply();
}

// For the projection view's switch: put the HDTF again.
export async function putHdtf(): Promise<void> { sampleFeature.mode = 'hdtf'; await apply(); }

init();
