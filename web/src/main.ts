// mvtf studio: the browser UI over the server's API. Slice panels (one per attribute,
// synchronised cursor/pan/zoom/slice/axis, §4.6.1), the inspection lens (§5.1), the
// boundary-confidence overlay and the live-wire lasso (§5.2), GuideME extraction (§5.3),
// the 3D view with its image-space lasso (§5.4) and the group manager. All computation
// happens on the server; this file draws and forwards input.

import './style.css';
import {
  ApiError, Convention, DatasetInfo, ExtractResult, Groups, ds, getBitmap, getJson, overwrite, query, sendJson,
} from './api';
import { LassoState, thinFreehand } from './lasso';
import * as studio from './studio';
import './samples';
import './hdtf';
import './projection';
import './refine';
import './prompts';
import './combined';
import './derive';
import * as planes from './planes';
import './ruler';
import {
  Point, SliceView, Window, canvasToImage, canvasToPixel, clamp, fitScale, imageMatrix, imageToCanvas, panBy,
  autoExaggeration, axisIndex, pixelSize, pixelToCanvas, ctPresets, sliceLabel, dragWindow, looksLikeHounsfield, presetWindow, scaleWindow, screenShape, sliceShape, volumeMl,
  zoomAt,
} from './view';

type Axis = 'x' | 'y' | 'z';
// The built-in tools, plus those the editors add (studio.addSliceTool).
type Tool = 'pan' | 'livewire' | 'freehand' | 'lens' | string;

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const COLORMAPS = ['gray', 'viridis', 'magma', 'hot', 'seismic'];

interface Panel {
  attribute: string;
  canvas: HTMLCanvasElement;
  image?: ImageBitmap;
  colormap: string;
  colormapSelect: HTMLSelectElement;
  window: Window;
  range: Window;
  initial: Window;  // the window it opened with (R resets to it)
  key: string;  // what `image` shows, to drop stale responses
}

const state = {
  datasets: [] as DatasetInfo[],
  dataset: null as DatasetInfo | null,
  axis: 'z' as Axis,
  index: 0,
  view: { width: 1, height: 1, center: { x: 0.5, y: 0.5 }, zoom: 1 } as SliceView,
  cursor: null as Point | null,
  tool: 'livewire' as Tool,
  panels: [] as Panel[],
  context: '',
  contextImage: undefined as ImageBitmap | undefined,
  contextMix: 0,
  labelsImage: undefined as ImageBitmap | undefined,
  truth: { on: false, opacity: 0.4, image: undefined as ImageBitmap | undefined },
  exaggerate2d: 1,  // a survey's vertical exaggeration on its inline and crossline slices
  confImage: undefined as ImageBitmap | undefined,
  lens: { x: 0, y: 0, size: 96, on: false },
  boundary: [] as string[],
  boundaryChosen: false,  // ticked by the user: the panel drawn on no longer picks it
  conf: { on: false, lo: 0.1, hi: 1, opacity: 0.7 },
  lasso: new LassoState(),
  wire: '' as string,
  livePath: [] as Point[],
  groups: null as Groups | null,
  selected: 0,
  // geometry, exaggerate_z: how the server lays the volume out (render::display_grid).
  view3d: { azimuth: 30, elevation: 20, zoom: 1, geometry: 'physical' as 'physical' | 'index', exaggerate_z: 1, z_down: false,
            context: 3, clip: '' },
  axes3d: [] as [number, number][],  // where the world axes point on the last frame (X-Mvtf-Axes)
  lasso3d: [] as Point[],
  frames: 0,
  frameVersion: -1,  // the groups version the last full 3D frame shows
};

// ---------------------------------------------------------------- status line and errors

// The status line; an error also stays in the banner above the panels, naming what failed,
// until the user dismisses it (or the next error replaces it): a later "done" must not
// wipe it before it was read.
function status(text: string, kind: 'info' | 'busy' | 'error' = 'info'): void {
  const s = $('status');
  s.textContent = text;
  s.className = kind;
  if (kind === 'error') {
    $('error-text').textContent = text;
    $('error').hidden = false;
  }
}

async function attempt<T>(what: string, f: () => Promise<T>): Promise<T | undefined> {
  try {
    return await f();
  } catch (e) {
    if ((e as Error).name === 'AbortError') return undefined;
    const msg = e instanceof ApiError ? `${e.message}${e.field ? ` (${e.field})` : ''}` : String(e);
    status(`${what} failed: ${msg}`, 'error');
    return undefined;
  }
}

// ---------------------------------------------------------------- slices

function sliceCount(d: DatasetInfo, axis: Axis): number {
  return d.dims[axisIndex[axis]];
}

function convention(): Convention {
  return ($<HTMLSelectElement>('convention').value as Convention) || 'radiological';
}

async function setWindowPreset(p: Panel, choice: string): Promise<void> {
  const ct = ctPresets.find((q) => q.name === choice);
  if (choice === 'auto') {
    const r = await getJson<{ lo: number; hi: number }>(`${ds(state.dataset!.id)}/window?${query({ attribute: p.attribute, lo: 1, hi: 99 })}`);
    p.window = r.hi > r.lo ? { lo: r.lo, hi: r.hi } : { ...p.range };
  } else if (choice === 'full') p.window = { ...p.range };
  else if (ct) p.window = presetWindow(ct);
  else return;
  status(`${p.attribute}: window ${p.window.lo.toPrecision(4)} – ${p.window.hi.toPrecision(4)}`);
  await loadPanel(p);
}

// A slice pixel's shape on screen: mm, or square voxels for a survey, whose inline and
// crossline slices (rows along time) are stretched by the vertical exaggeration.
function slicePixel(d: DatasetInfo, axis: Axis): [number, number] {
  const [w, h] = pixelSize(d.spacing, d.display.geometry, axis);
  return d.display.z_down && axis !== 'z' ? [w, h * state.exaggerate2d] : [w, h];
}

function buildPanels(): void {
  const host = $('panels');
  host.innerHTML = '';
  const d = state.dataset!;
  state.panels = d.attributes.map((a) => {
    const fig = document.createElement('figure');
    const cap = document.createElement('figcaption');
    const name = document.createElement('span');
    name.textContent = a.name;
    const cm = document.createElement('select');
    for (const c of COLORMAPS) cm.add(new Option(c, c));
    // Window/level: auto from the volume's 1st-99th percentiles, the full range, the CT presets.
    const wl = document.createElement('select');
    wl.className = 'window-preset';
    wl.title = 'window/level (a right-drag sets it; R resets)';
    wl.add(new Option('W/L', ''));
    wl.add(new Option('auto 1–99 %', 'auto'));
    wl.add(new Option('full range', 'full'));
    if (looksLikeHounsfield({ lo: a.min, hi: a.max }))
      for (const q of ctPresets) wl.add(new Option(`${q.name} ${q.width}/${q.level}`, q.name));
    const canvas = document.createElement('canvas');
    canvas.dataset.attribute = a.name;
    cap.append(name, wl, cm);
    fig.append(cap, canvas);
    host.append(fig);
    // A survey's signed amplitudes in the diverging map geophysicists read them in (OpendTect,
    // Petrel), with the window symmetric about zero so that zero is its middle.
    const signed = d.display.axes[0].name === 'inline' && a.min < 0 && a.max > 0;
    const m = Math.max(-a.min, a.max);
    const initial = signed ? { lo: -m, hi: m } : { lo: a.min, hi: a.max };
    const p: Panel = { attribute: a.name, canvas, colormap: signed ? 'seismic' : 'gray', colormapSelect: cm,
                       window: { ...initial }, range: { lo: a.min, hi: a.max }, initial, key: '' };
    cm.value = p.colormap;
    cm.onchange = () => { p.colormap = cm.value; void loadPanel(p); };
    wl.onchange = () => { const choice = wl.value; wl.value = ''; void attempt('window', () => setWindowPreset(p, choice)); };
    attachPanelInput(p);
    return p;
  });
  sizePanels();
}

// Panels fill the space in the grid (columns × rows) that shows the slice largest.
function sizePanels(): void {
  const host = $('panels');
  const n = state.panels.length;
  if (!n) return;
  const gap = 8, caption = 28;
  let best = { scale: 0, w: 160, h: 160 };
  for (let cols = 1; cols <= n; cols++) {
    const rows = Math.ceil(n / cols);
    const w = Math.floor((host.clientWidth - gap * (cols + 1)) / cols) - 2;
    const h = Math.floor((host.clientHeight - gap * (rows + 1)) / rows) - caption;
    const [sw, sh] = screenShape(state.view);
    const scale = Math.min(w / sw, h / sh);
    if (w >= 120 && h >= 120 && scale > best.scale) best = { scale, w, h };
  }
  for (const p of state.panels) { p.canvas.width = best.w; p.canvas.height = best.h; }
  drawAll();
}

function sliceUrl(attribute: string, colormap: string, w: Window): string {
  const d = state.dataset!;
  return `${ds(d.id)}/slice?${query({ attribute, axis: state.axis, index: state.index, colormap, lo: w.lo, hi: w.hi })}`;
}

async function loadPanel(p: Panel): Promise<void> {
  const url = sliceUrl(p.attribute, p.colormap, p.window);
  p.key = url;
  const r = await attempt(`slice ${p.attribute}`, () => getBitmap(url));
  if (r && p.key === url) {
    p.image = r.bitmap;
    draw(p);
  }
}

async function loadContext(): Promise<void> {
  const d = state.dataset!;
  const a = d.attributes.find((x) => x.name === state.context)!;
  const r = await attempt('context slice', () => getBitmap(sliceUrl(a.name, 'gray', { lo: a.min, hi: a.max })));
  if (r) { state.contextImage = r.bitmap; drawAll(); }
}

async function loadLabels(): Promise<void> {
  const d = state.dataset!;
  const r = await attempt('labels', () => getBitmap(`${ds(d.id)}/labels/slice?${query({ axis: state.axis, index: state.index, v: state.groups?.version ?? 0 })}`));
  if (r) { state.labelsImage = r.bitmap; drawAll(); }
}

async function loadTruth(): Promise<void> {
  const d = state.dataset!;
  if (!state.truth.on || !d.truth) { state.truth.image = undefined; drawAll(); return; }
  const r = await attempt('truth labels', () => getBitmap(`${ds(d.id)}/labels/slice?${query({ axis: state.axis, index: state.index, truth: 1 })}`));
  if (r) { state.truth.image = r.bitmap; drawAll(); }
}

// The dataset's own labels, read-only: name and colour, and the Dice of the selected group against each.
function renderTruth(): void {
  const d = state.dataset!;
  $('truth-box').hidden = !d.truth;
  const ul = $('truth-list');
  ul.innerHTML = '';
  for (const t of d.truth ?? []) {
    const li = document.createElement('li');
    li.dataset.label = String(t.id);
    const sw = document.createElement('span');
    sw.className = 'swatch'; sw.style.background = t.color;
    const name = document.createElement('span');
    name.textContent = `${t.id} ${t.name || `Label ${t.id}`}`;
    const dice = document.createElement('button');
    dice.textContent = 'Dice'; dice.title = `Dice and Jaccard of the selected group against label ${t.id}`;
    dice.onclick = () => void attempt('Dice', async () => {
      if (!state.selected) throw new ApiError(400, 'select a group first', 'label');
      const r = await getJson<{ dice: number; jaccard: number }>(`${ds(d.id)}/dice?${query({ label: state.selected, truth: t.id })}`);
      status(`group ${state.selected} against ${t.name || `label ${t.id}`}: Dice ${r.dice.toFixed(3)}, Jaccard ${r.jaccard.toFixed(3)}`);
    });
    li.append(sw, ' ', name, ' ', dice);
    ul.append(li);
  }
}

async function loadConfidence(): Promise<void> {
  if (!state.conf.on || state.boundary.length === 0) { state.confImage = undefined; drawAll(); return; }
  const d = state.dataset!;
  const lo = clamp(state.conf.lo, 0, 0.99), hi = clamp(Math.max(state.conf.hi, lo + 0.01), 0, 1);
  const r = await attempt('boundary confidence', () => getBitmap(`${ds(d.id)}/confidence?${query({ axis: state.axis, index: state.index, attributes: state.boundary.join(','), lo, hi })}`));
  if (r) { state.confImage = r.bitmap; drawAll(); }
}

async function loadSlice(): Promise<void> {
  $<HTMLInputElement>('slice').value = String(state.index);
  $('slice-number').textContent = String(state.index);
  const d = state.dataset!;
  $('plane').textContent = sliceLabel(d.display.axes[axisIndex[state.axis]], state.index) || studio.orientation(state.axis).plane;
  studio.emit('slice');
  await Promise.all([...state.panels.map(loadPanel), loadContext(), loadLabels(), loadTruth(), loadConfidence()]);
}

function setAxis(axis: Axis): void {
  const d = state.dataset!;
  state.axis = axis;
  const [w, h] = sliceShape(d.dims, axis);
  state.view = { width: w, height: h, center: { x: w / 2, y: h / 2 }, zoom: 1, orient: studio.orientation(axis), pixel: slicePixel(d, axis) };
  state.lens = { ...state.lens, x: w / 2, y: h / 2 };
  sizePanels();
  const n = sliceCount(d, axis);
  const s = $<HTMLInputElement>('slice');
  s.max = String(n - 1);
  state.index = Math.floor(n / 2);
  clearLasso();
  document.querySelectorAll<HTMLButtonElement>('#axes button').forEach((b) => b.classList.toggle('on', b.dataset.axis === axis));
  void loadSlice();
}

function setIndex(i: number): void {
  const n = sliceCount(state.dataset!, state.axis);
  const next = clamp(Math.round(i), 0, n - 1);
  if (next === state.index) return;
  state.index = next;
  clearLasso();
  void loadSlice();
}

// ---------------------------------------------------------------- drawing

function drawAll(): void {
  state.panels.forEach(draw);
}

function draw(p: Panel): void {
  rememberView();
  const ctx = p.canvas.getContext('2d')!;
  const W = p.canvas.width, H = p.canvas.height, v = state.view;
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.fillStyle = '#111';
  ctx.fillRect(0, 0, W, H);
  const s = fitScale(v, W, H);
  ctx.imageSmoothingEnabled = false;
  // Slice images come in the server's layout; the matrix orients them (view.ts).
  const put = (img: CanvasImageSource | undefined, alpha: number) => {
    if (!img || alpha <= 0) return;
    ctx.save();
    ctx.globalAlpha = alpha;
    ctx.setTransform(...imageMatrix(v, W, H));
    ctx.drawImage(img, 0, 0, v.width, v.height);
    ctx.restore();
  };
  // §4.6.1: the context under the attribute, showing through as much as the mix says.
  put(state.contextImage, 1);
  put(p.image, 1 - state.contextMix);
  // §5.1: inside the lens, the lens attribute over the context.
  const lensAttr = state.boundary[0];
  const lensPanel = state.panels.find((q) => q.attribute === lensAttr);
  if (state.lens.on && lensPanel?.image) {
    const c = imageToCanvas(v, W, H, state.lens);
    const half = state.lens.size / 2;
    ctx.save();
    ctx.beginPath();
    ctx.rect(c.x - half, c.y - half, 2 * half, 2 * half);
    ctx.clip();
    put(state.contextImage, 1);
    put(lensPanel.image, 0.85);
    ctx.restore();
    ctx.strokeStyle = '#ffd24a';
    ctx.lineWidth = 1.5;
    ctx.strokeRect(c.x - half, c.y - half, 2 * half, 2 * half);
    ctx.fillStyle = '#ffd24a';
    ctx.font = '11px sans-serif';
    ctx.fillText(lensAttr, c.x - half + 3, c.y - half + 12);
  }
  if (state.conf.on) put(state.confImage, state.conf.opacity);
  if (state.truth.on) put(state.truth.image, state.truth.opacity);
  put(state.labelsImage, 0.5);
  for (const overlay of studio.sliceOverlays) overlay(ctx, (q) => imageToCanvas(v, W, H, q), s, put);
  drawLasso(ctx, W, H);
  studio.drawLetters(ctx, v, W, H, studio.orientation(state.axis).letters);
  if (state.cursor) {
    const c = pixelToCanvas(v, W, H, state.cursor);
    ctx.strokeStyle = 'rgba(255,255,255,0.7)';
    ctx.lineWidth = 1;
    ctx.beginPath();
    ctx.moveTo(c.x - 6, c.y); ctx.lineTo(c.x + 6, c.y);
    ctx.moveTo(c.x, c.y - 6); ctx.lineTo(c.x, c.y + 6);
    ctx.stroke();
  }
}

function drawPath(ctx: CanvasRenderingContext2D, W: number, H: number, path: Point[], color: string, close = false): void {
  if (path.length < 2) return;
  ctx.strokeStyle = color;
  ctx.lineWidth = 2;
  ctx.beginPath();
  path.forEach((q, i) => {
    const c = pixelToCanvas(state.view, W, H, q);
    if (i === 0) ctx.moveTo(c.x, c.y); else ctx.lineTo(c.x, c.y);
  });
  if (close) ctx.closePath();
  ctx.stroke();
}

function drawLasso(ctx: CanvasRenderingContext2D, W: number, H: number): void {
  const l = state.lasso;
  if (l.freehand) {
    drawPath(ctx, W, H, l.anchors, '#4af2a1', l.closed);
    return;
  }
  for (const seg of l.segments) drawPath(ctx, W, H, seg, l.closed ? '#4af2a1' : '#39c0ff');
  if (!l.closed) drawPath(ctx, W, H, state.livePath, '#ffe066');
  ctx.strokeStyle = '#ff5a5a';
  ctx.lineWidth = 1.5;
  for (const a of l.anchors) {
    const c = pixelToCanvas(state.view, W, H, a);
    ctx.strokeRect(c.x - 3, c.y - 3, 6, 6);
  }
}

// ---------------------------------------------------------------- live-wire lasso

function clearLasso(): void {
  if (state.wire) void sendJson('DELETE', `/api/livewire/${state.wire}`).catch(() => undefined);
  state.lasso.clear();
  state.wire = '';
  state.livePath = [];
  drawAll();
}

function boundaryOrFail(): string[] {
  if (state.boundary.length === 0) throw new ApiError(400, 'choose at least one boundary attribute in the lens panel', 'boundary');
  return state.boundary;
}

async function startWire(anchor: Point): Promise<void> {
  const d = state.dataset!;
  const r = await sendJson<{ wire: string }>('POST', `${ds(d.id)}/livewire`, {
    axis: state.axis, index: state.index, boundary: boundaryOrFail(), anchor: [anchor.x, anchor.y],
    avoid: state.lasso.drawn().map((q) => [q.x, q.y]),
  });
  if (state.wire) void sendJson('DELETE', `/api/livewire/${state.wire}`).catch(() => undefined);
  state.wire = r.wire;
}

async function wirePath(target: Point): Promise<Point[]> {
  const r = await getJson<{ path: [number, number][] }>(`/api/livewire/${state.wire}/path?${query({ x: target.x, y: target.y })}`);
  return r.path.map(([x, y]) => ({ x, y }));
}

async function segment(from: Point, to: Point): Promise<Point[]> {
  const d = state.dataset!;
  const r = await sendJson<{ path: [number, number][] }>('POST', `${ds(d.id)}/livewire/segment`, {
    axis: state.axis, index: state.index, boundary: boundaryOrFail(), from: [from.x, from.y], to: [to.x, to.y],
  });
  return r.path.map(([x, y]) => ({ x, y }));
}

let pending: Point | null = null, inFlight = false;
// One path request at a time; the latest cursor position wins.
async function followCursor(p: Point): Promise<void> {
  pending = p;
  if (inFlight || !state.wire) return;
  inFlight = true;
  try {
    while (pending) {
      const target = pending;
      pending = null;
      const path = await wirePath(target);
      if (!state.lasso.closed) state.livePath = path;
      drawAll();
    }
  } catch (e) {
    void attempt('live-wire', () => Promise.reject(e));
  } finally {
    inFlight = false;
  }
}

async function clickAnchor(p: Point): Promise<void> {
  const l = state.lasso;
  if (l.closed || l.freehand) return;
  if (l.closesAt(p, 3)) return closeLasso();
  if (l.repeatsLast(p, 1)) return;
  if (l.anchors.length > 0) l.segments.push(await wirePath(p));
  l.anchors.push(p);
  state.livePath = [];
  await startWire(p);
  status(`${l.anchors.length} anchor(s) along the edges of ${state.boundary.join(' + ')}; click the first anchor or press Enter to close`);
  drawAll();
}

async function closeLasso(): Promise<void> {
  const l = state.lasso;
  if (l.closed || l.anchors.length < 3) { status('a lasso needs at least three anchors', 'error'); return; }
  l.segments.push(await wirePath(l.anchors[0]));
  l.closed = true;
  state.livePath = [];
  status('lasso closed: drag an anchor to edit it, or Extract (E)');
  drawAll();
}

async function moveAnchor(i: number, to: Point): Promise<void> {
  const l = state.lasso;
  const n = l.anchors.length;
  l.anchors[i] = to;
  const [inc, out] = l.segmentsOf(i);
  if (inc >= 0) l.segments[inc] = await segment(l.anchors[inc], to);
  if (out >= 0) l.segments[out] = await segment(to, l.anchors[(i + 1) % n]);
  if (!l.closed && i === n - 1) await startWire(to);
  drawAll();
}

// ---------------------------------------------------------------- values under the cursor

interface Probe { voxel: [number, number, number]; world: [number, number, number]; values: { name: string; value: number | null }[]; group: number; truth: number | null; }

// The voxel of slice pixel p (core/slice.hpp: rows are the slice's higher axis).
function voxelOf(p: Point): [number, number, number] {
  const i = state.index;
  return state.axis === 'z' ? [p.x, p.y, i] : state.axis === 'y' ? [p.x, i, p.y] : [i, p.x, p.y];
}

let probing = false, nextProbe: Point | null = null;
// Every channel's value under the cursor, one request at a time (the latest position wins).
async function probeAt(p: Point): Promise<void> {
  nextProbe = p;
  if (probing) return;
  probing = true;
  try {
    while (nextProbe) {
      const [x, y, z] = voxelOf(nextProbe);
      nextProbe = null;
      const r = await getJson<Probe>(`${ds(state.dataset!.id)}/probe?${query({ x, y, z })}`);
      const f = (v: number | null) => (v === null ? 'NaN' : v.toPrecision(4));
      const mm = state.dataset!.display.z_down ? '' : ` (${r.world.map((w) => w.toFixed(1)).join(', ')} mm)`;
      const named = state.dataset!.truth?.find((t) => t.id === r.truth)?.name;
      const truth = r.truth === null ? '' : ` · truth ${r.truth}${named ? ` ${named}` : ''}`;
      $('probe').textContent = `${r.voxel.join(', ')}${mm} · ${r.values.map((v) => `${v.name} ${f(v.value)}`).join(' · ')} · group ${r.group}${truth}`;
    }
  } catch {
    $('probe').textContent = '';  // a dataset switch or a slice change in flight: the next move asks again
  } finally {
    probing = false;
  }
}

// ---------------------------------------------------------------- panel input

function eventPoint(e: MouseEvent, canvas: HTMLCanvasElement): Point {
  const r = canvas.getBoundingClientRect();
  return { x: ((e.clientX - r.left) * canvas.width) / r.width, y: ((e.clientY - r.top) * canvas.height) / r.height };
}

// A lasso follows the edges of the panel it is drawn on (drawing on FLAIR follows FLAIR's),
// unless the user ticked the boundary attributes themselves.
function boundaryFromPanel(p: Panel): void {
  if (state.boundaryChosen || (state.boundary.length === 1 && state.boundary[0] === p.attribute)) return;
  setBoundary([p.attribute]);
  void loadConfidence();
}

function attachPanelInput(p: Panel): void {
  const c = p.canvas;
  let drag: { kind: 'pan' | 'anchor' | 'freehand' | 'lens' | 'editor' | 'window'; start: Point; center: Point; anchor: number; moved: boolean; points: Point[] } | null = null;
  c.addEventListener('contextmenu', (e) => e.preventDefault());  // the right button sets window/level
  c.addEventListener('mousedown', (e) => {
    const at = eventPoint(e, c);
    if (e.button === 2) {  // window/level from this window (center holds lo, hi)
      drag = { kind: 'window', start: at, center: { x: p.window.lo, y: p.window.hi }, anchor: -1, moved: false, points: [] };
      return;
    }
    const px = canvasToPixel(state.view, c.width, c.height, at);
    const img = canvasToImage(state.view, c.width, c.height, at);
    const radius = 6 / fitScale(state.view, c.width, c.height);
    const tool = e.button === 1 ? 'pan' : state.tool;
    if (tool === 'livewire' && px) {
      const near = state.lasso.anchorNear(px, radius);
      const closing = state.lasso.closesAt(px, radius);
      if (near >= 0 && !closing) { drag = { kind: 'anchor', start: at, center: img, anchor: near, moved: false, points: [] }; return; }
    }
    if (tool === 'freehand' && px) {
      clearLasso();
      state.lasso.freehand = true;
      drag = { kind: 'freehand', start: at, center: img, anchor: -1, moved: false, points: [img] };
      return;
    }
    const editorTool = studio.sliceTools.get(tool);
    if (editorTool && px && e.button === 0) {
      drag = { kind: 'editor', start: at, center: img, anchor: -1, moved: false, points: [] };
      editorTool.down(img);
      return;
    }
    if (tool === 'lens') { drag = { kind: 'lens', start: at, center: img, anchor: -1, moved: false, points: [] }; state.lens.x = img.x; state.lens.y = img.y; drawAll(); return; }
    if (tool === 'pan') drag = { kind: 'pan', start: at, center: { ...state.view.center }, anchor: -1, moved: false, points: [] };
  });
  c.addEventListener('mousemove', (e) => {
    const at = eventPoint(e, c);
    const px = canvasToPixel(state.view, c.width, c.height, at);
    state.cursor = px;
    if (px) void probeAt(px);
    if (drag?.kind === 'window') {
      p.window = dragWindow({ lo: drag.center.x, hi: drag.center.y }, p.range, at.x - drag.start.x, at.y - drag.start.y, c.width, c.height);
      void loadPanel(p);
    } else if (drag?.kind === 'pan') {
      state.view = panBy({ ...state.view, center: drag.center }, c.width, c.height, drag.start, at);
    } else if (drag?.kind === 'editor') {
      studio.sliceTools.get(state.tool)?.move(canvasToImage(state.view, c.width, c.height, at));
    } else if (drag?.kind === 'lens') {
      const img = canvasToImage(state.view, c.width, c.height, at);
      state.lens.x = img.x; state.lens.y = img.y;
    } else if (drag?.kind === 'freehand') {
      drag.points.push(canvasToImage(state.view, c.width, c.height, at));
      state.lasso.anchors = thinFreehand(drag.points, 1);
    } else if (drag?.kind === 'anchor' && px) {
      drag.moved = true;
      state.lasso.anchors[drag.anchor] = px;
    } else if (state.tool === 'livewire' && px && state.wire && !state.lasso.closed) {
      void followCursor(px);
    }
    drawAll();
  });
  c.addEventListener('mouseup', (e) => {
    const at = eventPoint(e, c);
    const px = canvasToPixel(state.view, c.width, c.height, at);
    const d = drag;
    drag = null;
    if (d?.kind === 'window') { status(`${p.attribute}: window ${p.window.lo.toPrecision(4)} … ${p.window.hi.toPrecision(4)} (R resets)`); return; }
    if (d?.kind === 'editor') { studio.sliceTools.get(state.tool)?.up(canvasToImage(state.view, c.width, c.height, at)); return; }
    if (d?.kind === 'anchor') {
      if (d.moved && px) void attempt('moving the anchor', () => moveAnchor(d.anchor, px));
      else if (px) void attempt('anchor', () => clickAnchor(px));
      return;
    }
    if (d?.kind === 'freehand') {
      boundaryFromPanel(p);
      state.lasso.anchors = thinFreehand(d.points, 2);
      state.lasso.closed = state.lasso.anchors.length >= 3;
      status(state.lasso.closed ? `freehand lasso of ${state.lasso.anchors.length} points: Extract (E)` : 'draw a larger outline', state.lasso.closed ? 'info' : 'error');
      drawAll();
      return;
    }
    if (!d && state.tool === 'livewire' && px && e.button === 0) {
      if (!state.lasso.anchors.length) boundaryFromPanel(p);
      void attempt('anchor', () => clickAnchor(px));
    }
  });
  c.addEventListener('mouseleave', () => { state.cursor = null; drawAll(); });
  c.addEventListener('dblclick', () => { if (state.tool === 'livewire') void attempt('closing the lasso', closeLasso); });
  c.addEventListener('wheel', (e) => {
    e.preventDefault();
    const steps = e.deltaY < 0 ? 1 : -1;
    // As 3D Slicer and ITK-SNAP: the wheel scrolls slices, Ctrl+wheel zooms; Shift+wheel
    // narrows or widens this panel's window.
    if (e.ctrlKey || e.metaKey) {
      state.view = zoomAt(state.view, c.width, c.height, eventPoint(e, c), steps > 0 ? 1.2 : 1 / 1.2);
      drawAll();
      return;
    }
    if (!e.shiftKey) { setIndex(state.index + steps); return; }
    p.window = scaleWindow(p.window, steps, p.range);
    void loadPanel(p);
  }, { passive: false });
}

// ---------------------------------------------------------------- GuideME, groups, 3D

async function extract(): Promise<void> {
  const l = state.lasso;
  if (!l.closed) { status('close the lasso first (Enter)', 'error'); return; }
  const d = state.dataset!;
  const deep = $<HTMLInputElement>('tune-3d').checked;  // the reference with its tuning options (full scan, 3D)
  status(`extracting the feature with GuideME${deep ? ' (3D tuning)' : ''}…`, 'busy');
  const r = await sendJson<ExtractResult>('POST', `${ds(d.id)}/extract`, {
    axis: state.axis, index: state.index, boundary: boundaryOrFail(), anchors: l.anchors.map((a) => [a.x, a.y]),
    overwrite: overwrite(), ...(deep ? { full_scan: true, tuning_depth: 16 } : {}),
  });
  state.selected = r.label;
  clearLasso();
  const kept = r.kept_by_others ? `; ${r.kept_by_others} of its voxels stay with other groups (other groups: ${overwrite()})` : '';
  const done = `extracted "${r.name}" (label ${r.label}): ${r.voxels} voxels in ${r.elapsed_ms.toFixed(0)} ms (GuideME ${r.times_ms.total.toFixed(0)} ms, ${r.iterations} tuning steps)${kept}`;
  // A result the sanity checks doubt is not reported as a success, nor one left empty.
  if (r.voxels === 0) status(`${done}. The group is empty: its voxels all belong to other groups`, 'error');
  else if (r.warnings.length) status(`${done}. Check it: ${r.warnings.join('; ')}`, 'error');
  else status(done);
  await refreshGroups();
}

interface GroupStats {
  voxels: number; ml: number;
  attributes: { name: string; count: number; mean: number | null; sd: number | null; min: number | null; max: number | null }[];
}

// ROI statistics, as a radiologist reads them off a segment: volume, and per channel mean ± sd [min, max].
async function showStats(id: number, name: string): Promise<void> {
  const s = await getJson<GroupStats>(`${ds(state.dataset!.id)}/groups/${id}/stats`);
  const f = (x: number | null) => (x === null ? '–' : x.toPrecision(4));
  const per = s.attributes.map((a) => `${a.name} ${f(a.mean)} ± ${f(a.sd)} [${f(a.min)}, ${f(a.max)}]`).join('; ');
  const size = state.dataset!.display.z_down ? `${s.voxels} voxels` : `${s.voxels} voxels, ${s.ml.toFixed(2)} ml`;
  status(`group ${id} "${name}": ${size}; ${per}`);
}

async function refreshGroups(g?: Groups): Promise<void> {
  const d = state.dataset!;
  state.groups = g ?? (await getJson<Groups>(`${ds(d.id)}/groups`));
  renderGroups();
  studio.emit('groups');
  // The 3D frames follow without being awaited: an edit is done when its overlays are, so
  // a widget drag's next PUT does not wait for the 3D view (a newer frame supersedes).
  void progressive();
  await loadLabels();
}

// A coarse frame at once (superseding one in flight), then the full one.
async function progressive(): Promise<void> {
  await render3d(2, true);
  await render3d(0);
}

function renderGroups(): void {
  const g = state.groups!;
  const ul = $('groups');
  ul.innerHTML = '';
  if (!g.groups.some((x) => x.id === state.selected)) state.selected = g.groups.length ? g.groups[g.groups.length - 1].id : 0;
  for (const grp of g.groups) {
    const li = document.createElement('li');
    li.dataset.label = String(grp.id);
    const pick = document.createElement('input');
    pick.type = 'radio'; pick.name = 'selected'; pick.checked = grp.id === state.selected; pick.title = 'the group the 3D lasso edits';
    pick.onchange = () => { state.selected = grp.id; };
    const color = document.createElement('input');
    color.type = 'color'; color.value = grp.color;
    color.onchange = () => void edit(grp.id, { color: color.value });
    const vis = document.createElement('input');
    vis.type = 'checkbox'; vis.checked = grp.visible; vis.title = 'visible';
    vis.onchange = () => void edit(grp.id, { visible: vis.checked });
    const name = document.createElement('input');
    name.value = grp.name; name.size = 12; name.className = 'group-name';
    name.onchange = () => void edit(grp.id, { name: name.value });
    const count = document.createElement('span');
    count.className = 'voxels'; count.textContent = `${grp.voxels} vx`;
    // In ml where the grid is a patient's (mm); a survey's cube has no such unit.
    const ml = document.createElement('span');
    ml.className = 'ml';
    if (!state.dataset!.display.z_down) {
      ml.textContent = `${volumeMl(grp.voxels, state.dataset!.spacing).toFixed(2)} ml`;
      ml.title = `${grp.voxels} voxels × ${state.dataset!.spacing.join(' × ')} mm`;
    }
    const kind = document.createElement('span');
    kind.className = 'group-kind';
    kind.textContent = grp.feature ? 'TF' : 'seg';
    kind.title = grp.feature ? `TF group of feature "${grp.feature}"` : 'segment group (extracted or refined)';
    const stats = document.createElement('button');
    stats.textContent = 'Σ'; stats.title = 'the group\'s statistics per channel (in the status line)';
    stats.className = 'group-stats';
    stats.onclick = () => void attempt('statistics', () => showStats(grp.id, grp.name));
    const del = document.createElement('button');
    del.textContent = '✕'; del.title = 'delete the group'; del.className = 'group-delete';
    del.onclick = () => void attempt('delete', async () => refreshGroups(await sendJson<Groups>('DELETE', `${ds(state.dataset!.id)}/groups/${grp.id}`)));
    li.append(pick, color, vis, name, kind, count, ml, stats, del);
    ul.append(li);
  }
  $<HTMLButtonElement>('undo').disabled = !g.can_undo;
  $<HTMLButtonElement>('redo').disabled = !g.can_redo;
  $('undo').title = g.can_undo ? `undo ${g.undo} (Ctrl+Z)` : 'nothing to undo';
  $('redo').title = g.can_redo ? `redo ${g.redo} (Ctrl+Shift+Z)` : 'nothing to redo';
}

async function edit(id: number, changes: Record<string, unknown>): Promise<void> {
  await attempt('group edit', async () => refreshGroups(await sendJson<Groups>('PATCH', `${ds(state.dataset!.id)}/groups/${id}`, changes)));
}

async function undoRedo(which: 'undo' | 'redo'): Promise<void> {
  await attempt(which, async () => {
    const g = await sendJson<Groups>('POST', `${ds(state.dataset!.id)}/${which}`);
    status(`${which} done`);
    await refreshGroups(g);
    studio.emit('features');
  });
}

let frameAbort: AbortController | null = null;
let frameBusy = false, frameWanted: number | null = null, frameSeq = 0;

// Progressive frames (§5.4): coarse (level 2) while orbiting, full at rest; a new request
// aborts the one in flight, and the server cancels its render too.
// `supersede`: a coarse frame that must show the newest state now (after an edit), not
// only when the frame in flight is done (orbiting).
async function render3d(level: number, supersede = false): Promise<void> {
  frameWanted = level;
  if (frameBusy && level > 0 && !supersede) return;
  frameAbort?.abort();
  const ctl = new AbortController();
  frameAbort = ctl;
  frameBusy = true;
  const d = state.dataset!;
  const c = $<HTMLCanvasElement>('view3d');
  const want = frameWanted;
  frameWanted = null;
  // seq: an aborted request may still reach the server after this one; numbered, it
  // cannot cancel this frame there (render::LatestFrame).
  const version = state.groups?.version ?? 0;
  const url = `${ds(d.id)}/render?${query({ ...state.view3d, width: c.width, height: c.height, level: want, client: clientId, seq: ++frameSeq, v: version })}`;
  try {
    const r = await getBitmap(url, ctl.signal);
    c.getContext('2d')!.drawImage(r.bitmap, 0, 0, c.width, c.height);
    const a = (r.response.headers.get('X-Mvtf-Axes') ?? '').split(',').map(Number);
    state.axes3d = a.length === 6 ? [[a[0], a[1]], [a[2], a[3]], [a[4], a[5]]] : [];
    state.frames++;
    if (!want) state.frameVersion = version;
    $('render-info').textContent = `${Number(r.response.headers.get('X-Mvtf-Render-Ms') ?? 0).toFixed(0)} ms${want ? ' (coarse)' : ''}`;
    drawLasso3d();
  } catch (e) {
    if ((e as Error).name !== 'AbortError' && !(e instanceof ApiError && e.status === 409)) void attempt('3D frame', () => Promise.reject(e));
  } finally {
    if (frameAbort === ctl) frameBusy = false;
    if (frameWanted !== null && frameAbort === ctl) void render3d(frameWanted);
  }
}

let lastFrame: ImageData | null = null;
function drawLasso3d(): void {
  const c = $<HTMLCanvasElement>('view3d');
  const ctx = c.getContext('2d')!;
  lastFrame = ctx.getImageData(0, 0, c.width, c.height);
  overlay3d();
}
function overlay3d(): void {
  const c = $<HTMLCanvasElement>('view3d');
  const ctx = c.getContext('2d')!;
  if (lastFrame) ctx.putImageData(lastFrame, 0, 0);
  drawAxesMarker(ctx, c.height);
  const pts = state.lasso3d;
  if (pts.length < 2) return;
  ctx.strokeStyle = '#4af2a1';
  ctx.lineWidth = 2;
  ctx.beginPath();
  pts.forEach((p, i) => (i ? ctx.lineTo(p.x, p.y) : ctx.moveTo(p.x, p.y)));
  ctx.closePath();
  ctx.stroke();
}

// The orientation marker in the 3D view's corner, as Slicer and ParaView draw it: the world
// axes as the frame shows them, named by the patient's directions (L P S or R A S) where the
// data is in a patient frame, else x y z.
function drawAxesMarker(ctx: CanvasRenderingContext2D, H: number): void {
  if (state.axes3d.length !== 3) return;
  const d = state.dataset!;
  const names = d.frame === 'LPS' ? ['L', 'P', 'S'] : d.frame === 'RAS' ? ['R', 'A', 'S'] : ['x', 'y', 'z'];
  const colours = ['#ff5a5a', '#4af26a', '#5aa0ff'];
  const o = { x: 34, y: H - 34 }, len = 24;
  ctx.save();
  ctx.lineWidth = 2;
  ctx.font = 'bold 11px sans-serif';
  ctx.textAlign = 'center';
  ctx.textBaseline = 'middle';
  state.axes3d.forEach(([dx, dy], k) => {
    if (!dx && !dy) return;
    ctx.strokeStyle = ctx.fillStyle = colours[k];
    ctx.beginPath();
    ctx.moveTo(o.x, o.y);
    ctx.lineTo(o.x + dx * len, o.y + dy * len);
    ctx.stroke();
    ctx.fillText(names[k], o.x + dx * (len + 8), o.y + dy * (len + 8));
  });
  ctx.restore();
}

function attach3dInput(): void {
  const c = $<HTMLCanvasElement>('view3d');
  let drag: { start: Point; az: number; el: number; lasso: boolean } | null = null;
  c.addEventListener('mousedown', (e) => {
    const at = eventPoint(e, c);
    drag = { start: at, az: state.view3d.azimuth, el: state.view3d.elevation, lasso: e.shiftKey };
    if (e.shiftKey) { state.lasso3d = [at]; overlay3d(); }
  });
  c.addEventListener('mousemove', (e) => {
    if (!drag) return;
    const at = eventPoint(e, c);
    if (drag.lasso) { state.lasso3d.push(at); overlay3d(); return; }
    state.view3d.azimuth = drag.az - (at.x - drag.start.x) * 0.5;
    state.view3d.elevation = clamp(drag.el + (at.y - drag.start.y) * 0.5, -89, 89);
    state.lasso3d = [];
    void render3d(2);
  });
  window.addEventListener('mouseup', () => {
    if (!drag) return;
    const d = drag;
    drag = null;
    if (d.lasso) {
      status(state.lasso3d.length >= 3 ? '3D lasso drawn: Keep or Remove applies it to the selected group' : 'draw a larger 3D lasso');
      return;
    }
    const clickTool = studio.viewTools.get(studio.viewTool.name);
    if (clickTool && state.view3d.azimuth === d.az && state.view3d.elevation === d.el) { clickTool.click(d.start); return; }
    void render3d(0);
  });
  c.addEventListener('wheel', (e) => {
    e.preventDefault();
    state.view3d.zoom = clamp(state.view3d.zoom * (e.deltaY < 0 ? 1.15 : 1 / 1.15), 0.2, 20);
    void progressive();
  }, { passive: false });
}

// The 3D view's layout: physical (the file's spacing) or unit voxels, z stretched. A survey
// in metres x milliseconds is a flat slab physically; its channels and lobes need voxels.
function showLayout(): void {
  $<HTMLSelectElement>('geometry3d').value = state.view3d.geometry;
  $<HTMLInputElement>('exaggerate3d').value = String(state.view3d.exaggerate_z);
  $<HTMLInputElement>('zdown3d').checked = state.view3d.z_down;
  $<HTMLInputElement>('context3d').value = String(state.view3d.context);
  $<HTMLSelectElement>('clip3d').value = state.view3d.clip;
}

function setLayout(geometry: 'physical' | 'index', exaggerate: number, zDown: boolean): void {
  if (!(exaggerate >= 0.1 && exaggerate <= 20)) { status('z exaggeration must lie in [0.1, 20]', 'error'); showLayout(); return; }
  state.view3d.geometry = geometry;
  state.view3d.exaggerate_z = exaggerate;
  state.view3d.z_down = zDown;
  state.lasso3d = [];  // drawn on the old layout
  void progressive();
}

async function refine3d(mode: 'keep' | 'remove'): Promise<void> {
  if (state.lasso3d.length < 3) { status('draw a lasso on the 3D view first (Shift+drag)', 'error'); return; }
  if (!state.selected) { status('select a group first', 'error'); return; }
  const c = $<HTMLCanvasElement>('view3d');
  await attempt(mode, async () => {
    const g = await sendJson<Groups>('POST', `${ds(state.dataset!.id)}/groups/${state.selected}/refine`, {
      mode, polygon: state.lasso3d.map((p) => [p.x, p.y]), view: { ...state.view3d, width: c.width, height: c.height },
    });
    state.lasso3d = [];
    status(`${mode}: ${g.removed} voxels removed from group ${state.selected}`);
    await refreshGroups(g);
  });
}

// ---------------------------------------------------------------- sessions and export

function viewState(): Record<string, unknown> {
  return {
    axis: state.axis, index: state.index, zoom: state.view.zoom, center: state.view.center, view3d: state.view3d,
    convention: convention(),
    boundary: state.boundary, context: state.context, contextMix: state.contextMix,
    windows: Object.fromEntries(state.panels.map((p) => [p.attribute, { ...p.window, colormap: p.colormap }])),
  };
}

async function refreshSessions(): Promise<void> {
  const r = await getJson<{ sessions: string[] }>('/api/sessions');
  const sel = $<HTMLSelectElement>('sessions');
  sel.innerHTML = '';
  for (const s of r.sessions) sel.add(new Option(s, s));
}

async function saveSession(): Promise<void> {
  const name = $<HTMLInputElement>('session-name').value;
  await attempt('saving the session', async () => {
    const r = await sendJson<{ path: string }>('POST', `${ds(state.dataset!.id)}/sessions`, { name, view: viewState() });
    status(`session saved to ${r.path}`);
    await refreshSessions();
    $<HTMLSelectElement>('sessions').value = name;
  });
}

async function loadSession(name: string): Promise<void> {
  await attempt('loading the session', async () => {
    const r = await sendJson<{ dataset: string; view: Record<string, any>; groups: Groups }>('POST', `/api/sessions/${encodeURIComponent(name)}/load`);
    if (r.dataset !== state.dataset?.id) await selectDataset(r.dataset);
    applyView(r.view);
    status(`session "${name}" loaded`);
    await refreshGroups(r.groups);
    studio.emit('features');
    await loadSlice();
  });
}

// A saved view (a session's, or the URL's) on the current dataset; the caller loads the slice.
function applyView(v: Record<string, any>): void {
  if (v.convention === 'radiological' || v.convention === 'neurological') $<HTMLSelectElement>('convention').value = v.convention;
  if (v.boundary) setBoundary(v.boundary);
  if (v.context) { state.context = v.context; $<HTMLSelectElement>('context').value = v.context; }
  if (typeof v.contextMix === 'number') state.contextMix = v.contextMix;
  if (v.view3d) { state.view3d = { ...state.view3d, ...v.view3d }; showLayout(); }
  if (v.axis) setAxis(v.axis);
  if (typeof v.index === 'number') { state.index = -1; setIndex(v.index); }
  if (v.windows) for (const p of state.panels) if (v.windows[p.attribute]) {
    const w = v.windows[p.attribute];
    p.window = { lo: w.lo, hi: w.hi };
    p.colormap = w.colormap ?? p.colormap;
    p.colormapSelect.value = p.colormap;
  }
  if (typeof v.zoom === 'number') state.view.zoom = v.zoom;
  if (v.center) state.view.center = v.center;
}

// The view lives in the URL's hash (the token stays in its query), so a reload keeps it.
let viewTimer = 0;
function rememberView(): void {
  if (!state.dataset) return;
  window.clearTimeout(viewTimer);
  viewTimer = window.setTimeout(() => {
    const v = { dataset: state.dataset!.id, ...viewState() };
    history.replaceState(null, '', `${location.pathname}${location.search}#view=${encodeURIComponent(JSON.stringify(v))}`);
  }, 250);
}

function viewInUrl(): Record<string, any> | null {
  const m = location.hash.match(/^#view=(.+)$/);
  if (!m) return null;
  try { return JSON.parse(decodeURIComponent(m[1])); } catch { return null; }
}

async function exportLabels(): Promise<void> {
  const path = $<HTMLInputElement>('export-path').value;
  await attempt('export', async () => {
    const r = await sendJson<{ path: string; groups: number }>('POST', `${ds(state.dataset!.id)}/export`, { path });
    status(`exported ${r.groups} group(s) to ${r.path}`);
  });
}

// A label map from ITK-SNAP, 3D Slicer or an earlier export replaces the groups (undoable).
async function importLabels(): Promise<void> {
  const path = $<HTMLInputElement>('export-path').value;
  await attempt('import', async () => {
    const r = await sendJson<{ path: string; groups: Groups }>('POST', `${ds(state.dataset!.id)}/import`, { path });
    await refreshGroups(r.groups);
    status(`imported ${r.groups.groups.length} group(s) from ${r.path}`);
  });
}

// ---------------------------------------------------------------- setup

function setTool(t: Tool): void {
  state.tool = t;
  document.querySelectorAll<HTMLButtonElement>('#tools button').forEach((b) => b.classList.toggle('on', b.dataset.tool === t));
}

function setBoundary(list: string[]): void {
  state.boundary = list.filter((n) => state.dataset!.attributes.some((a) => a.name === n));
  document.querySelectorAll<HTMLInputElement>('#boundary input').forEach((i) => { i.checked = state.boundary.includes(i.value); });
}

async function selectDataset(id: string): Promise<void> {
  const d = state.datasets.find((x) => x.id === id);
  if (!d) throw new ApiError(404, `no dataset ${id}`, 'dataset');
  state.dataset = d;
  $<HTMLSelectElement>('dataset').value = id;
  const ctx = $<HTMLSelectElement>('context');
  ctx.innerHTML = '';
  for (const a of d.attributes) ctx.add(new Option(a.name, a.name));
  state.context = d.context;
  ctx.value = d.context;
  const b = $('boundary');
  b.innerHTML = '';
  for (const a of d.attributes) {
    const l = document.createElement('label');
    const i = document.createElement('input');
    i.type = 'checkbox'; i.value = a.name;
    i.onchange = () => {
      const on = [...document.querySelectorAll<HTMLInputElement>('#boundary input')].filter((x) => x.checked).map((x) => x.value);
      state.boundary = on;
      state.boundaryChosen = true;
      clearLasso();
      void loadConfidence();
    };
    l.append(i, ` ${a.name}`);
    b.append(l);
  }
  setBoundary([d.attributes[Math.min(2, d.attributes.length - 1)].name]);
  state.boundaryChosen = false;
  state.view3d.geometry = d.display.geometry;
  state.view3d.z_down = d.display.z_down;
  state.view3d.exaggerate_z = 1;
  state.lasso3d = [];
  showLayout();
  buildPanels();
  renderTruth();
  $('convention-box').hidden = !d.frame;
  state.exaggerate2d = d.display.z_down ? autoExaggeration(d.dims) : 1;
  $<HTMLInputElement>('exaggerate2d').value = String(state.exaggerate2d);
  $('exaggerate2d-box').hidden = !d.display.z_down;
  document.querySelectorAll<HTMLButtonElement>('#axes button').forEach((b) => {
    // A survey's axes by their names (Inline, Crossline, Time), as OpendTect and Petrel show them.
    const named = d.display.axes[axisIndex[b.dataset.axis as Axis]].name;
    b.textContent = named ? named[0].toUpperCase() + named.slice(1) : b.dataset.axis!.toUpperCase();
    const plane = d.orientation.radiological[b.dataset.axis as Axis].plane;
    b.title = plane ? `${b.dataset.axis} slices: ${plane} (${b.dataset.axis!.toUpperCase()})` : `${b.dataset.axis} slices (${b.dataset.axis!.toUpperCase()})`;
  });
  setAxis('z');
  await refreshGroups();
  // The new dataset's line, never the previous one's.
  const holed = d.attributes.filter((a) => a.nonfinite > 0);
  if (holed.length) status(`${holed.map((a) => `${a.name}: ${a.nonfinite} NaN/Inf voxels`).join('; ')} (left out of the range, shown by no TF)`, 'error');
  else status(`${d.name}: ${d.dims.join('×')} voxels, ${d.attributes.length} attributes — click anchors along a boundary`);
  studio.emit('dataset');
}

const clientId = Math.random().toString(36).slice(2, 10);

function keys(e: KeyboardEvent): void {
  if ((e.target as HTMLElement).tagName === 'INPUT' && (e.target as HTMLInputElement).type !== 'range' && (e.target as HTMLInputElement).type !== 'checkbox') return;
  const k = e.key.toLowerCase();
  if ((e.ctrlKey || e.metaKey) && k === 'z') { e.preventDefault(); void undoRedo(e.shiftKey ? 'redo' : 'undo'); return; }
  if ((e.ctrlKey || e.metaKey) && k === 'y') { e.preventDefault(); void undoRedo('redo'); return; }
  if (e.ctrlKey || e.metaKey || e.altKey) return;
  const actions: Record<string, () => void> = {
    arrowup: () => setIndex(state.index + 1), pageup: () => setIndex(state.index + 10),
    arrowdown: () => setIndex(state.index - 1), pagedown: () => setIndex(state.index - 10),
    x: () => setAxis('x'), y: () => setAxis('y'), z: () => setAxis('z'),
    p: () => setTool('pan'), w: () => setTool('livewire'), f: () => setTool('freehand'), l: () => setTool('lens'),
    enter: () => void attempt('closing the lasso', closeLasso),
    escape: () => {
      const h = $('shortcuts');
      if (!h.hidden) { h.hidden = true; return; }
      clearLasso(); status('lasso cleared');
    },
    backspace: () => {
      const l = state.lasso;
      if (l.closed || l.freehand || !l.anchors.length) return;
      l.anchors.pop(); l.segments.pop();
      if (l.anchors.length) void attempt('anchor', () => startWire(l.anchors[l.anchors.length - 1])); else clearLasso();
      drawAll();
    },
    e: () => void attempt('Extract', extract),
    c: () => { const i = $<HTMLInputElement>('conf-on'); i.checked = !i.checked; i.dispatchEvent(new Event('change')); },
    '?': () => { const h = $('shortcuts'); h.hidden = !h.hidden; },
    r: () => { for (const q of state.panels) { q.window = { ...q.initial }; void loadPanel(q); } status('windows reset'); },
  };
  const tool = studio.toolKeys.get(k);
  const a = actions[k] ?? studio.keyActions.get(k) ?? (tool ? () => setTool(tool) : undefined);
  if (a) { e.preventDefault(); a(); }
}

// A file or folder under the server's root becomes a dataset of the session and is shown.
async function openPath(): Promise<void> {
  const path = $<HTMLInputElement>('open-path').value.trim();
  if (!path) throw new ApiError(400, 'type the path of a file or folder under the server root', 'path');
  status(`opening ${path}…`, 'busy');
  const d = await sendJson<DatasetInfo>('POST', '/api/datasets', { path });
  $<HTMLInputElement>('open-path').blur();  // the shortcuts (X/Y/Z, arrows) go to the slices again
  state.datasets.push(d);
  $<HTMLSelectElement>('dataset').add(new Option(d.name, d.id));
  await selectDataset(d.id);
  status(`opened ${path} as ${d.id}: ${d.dims.join(' × ')}, ${d.attributes.map((a) => a.name).join(', ')}`);
}

async function main(): Promise<void> {
  const r = await getJson<{ datasets: DatasetInfo[] }>('/api/datasets');
  state.datasets = r.datasets;
  if (!r.datasets.length) { status('no datasets: start `mvtf serve DATA`', 'error'); return; }
  const sel = $<HTMLSelectElement>('dataset');
  for (const d of r.datasets) sel.add(new Option(d.name, d.id));
  sel.onchange = () => void attempt('opening the dataset', () => selectDataset(sel.value));
  $('open').onclick = () => void attempt('Open', openPath);
  $<HTMLInputElement>('open-path').onkeydown = (e) => { if (e.key === 'Enter') void attempt('Open', openPath); };
  document.querySelectorAll<HTMLButtonElement>('#axes button').forEach((b) => { b.onclick = () => setAxis(b.dataset.axis as Axis); });
  document.querySelectorAll<HTMLButtonElement>('#tools button').forEach((b) => { b.onclick = () => setTool(b.dataset.tool as Tool); });
  $<HTMLInputElement>('slice').oninput = (e) => setIndex(Number((e.target as HTMLInputElement).value));
  $<HTMLSelectElement>('context').onchange = (e) => { state.context = (e.target as HTMLSelectElement).value; void loadContext(); };
  $<HTMLSelectElement>('convention').onchange = () => {
    if (!state.dataset) return;
    state.view = { ...state.view, orient: studio.orientation(state.axis) };
    sizePanels();
    studio.emit('view');
  };
  $<HTMLInputElement>('exaggerate2d').onchange = (e) => {
    const v = Number((e.target as HTMLInputElement).value);
    if (!(v > 0)) return;
    state.exaggerate2d = v;
    state.view = { ...state.view, pixel: slicePixel(state.dataset!, state.axis) };
    sizePanels();
  };
  $('error-close').onclick = () => { $('error').hidden = true; };
  $<HTMLInputElement>('truth-on').onchange = (e) => { state.truth.on = (e.target as HTMLInputElement).checked; void loadTruth(); };
  $<HTMLInputElement>('truth-opacity').oninput = (e) => { state.truth.opacity = Number((e.target as HTMLInputElement).value) / 100; drawAll(); };
  $<HTMLInputElement>('context-mix').oninput = (e) => { state.contextMix = Number((e.target as HTMLInputElement).value) / 100; drawAll(); };
  $<HTMLInputElement>('lens-on').onchange = (e) => { state.lens.on = (e.target as HTMLInputElement).checked; drawAll(); };
  $<HTMLInputElement>('lens-size').oninput = (e) => { state.lens.size = Number((e.target as HTMLInputElement).value); drawAll(); };
  $<HTMLInputElement>('conf-on').onchange = (e) => { state.conf.on = (e.target as HTMLInputElement).checked; void loadConfidence(); };
  $<HTMLInputElement>('conf-lo').onchange = (e) => { state.conf.lo = Number((e.target as HTMLInputElement).value); void loadConfidence(); };
  $<HTMLInputElement>('conf-hi').onchange = (e) => { state.conf.hi = Number((e.target as HTMLInputElement).value); void loadConfidence(); };
  $<HTMLInputElement>('conf-opacity').oninput = (e) => { state.conf.opacity = Number((e.target as HTMLInputElement).value) / 100; drawAll(); };
  $('extract').onclick = () => void attempt('Extract', extract);
  $('undo').onclick = () => void undoRedo('undo');
  $('redo').onclick = () => void undoRedo('redo');
  $<HTMLInputElement>('context3d').oninput = (e) => { state.view3d.context = Number((e.target as HTMLInputElement).value); void progressive(); };
  $<HTMLSelectElement>('clip3d').onchange = (e) => { state.view3d.clip = (e.target as HTMLSelectElement).value; void progressive(); };
  $('big3d').onclick = () => {
    const box = $('view3d-box'), c = $<HTMLCanvasElement>('view3d');
    const big = box.classList.toggle('big');
    c.width = c.height = big ? 768 : 384;
    state.lasso3d = [];
    void progressive();
  };
  $<HTMLSelectElement>('geometry3d').onchange = (e) => setLayout(
    (e.target as HTMLSelectElement).value as 'physical' | 'index', state.view3d.exaggerate_z, state.view3d.z_down);
  $<HTMLInputElement>('exaggerate3d').onchange = (e) =>
    setLayout(state.view3d.geometry, Number((e.target as HTMLInputElement).value), state.view3d.z_down);
  $<HTMLInputElement>('zdown3d').onchange = (e) =>
    setLayout(state.view3d.geometry, state.view3d.exaggerate_z, (e.target as HTMLInputElement).checked);
  $('keep').onclick = () => void refine3d('keep');
  $('remove').onclick = () => void refine3d('remove');
  $('export').onclick = () => void exportLabels();
  $('import').onclick = () => void importLabels();
  $('save').onclick = () => void saveSession();
  $('load').onclick = () => { const n = $<HTMLSelectElement>('sessions').value; if (n) void loadSession(n); };
  window.addEventListener('keydown', keys);
  window.addEventListener('resize', sizePanels);
  studio.connect({
    state: () => {
      const c = $<HTMLCanvasElement>('view3d');
      return { dataset: state.dataset, axis: state.axis, index: state.index, groups: state.groups, selected: state.selected,
               view3d: { ...state.view3d, width: c.width, height: c.height }, lasso3d: state.lasso3d };
    },
    refresh: refreshGroups,
    redraw: drawAll,
    reloadDataset: async () => { const { axis, index } = state; state.datasets = (await getJson<{ datasets: DatasetInfo[] }>('/api/datasets')).datasets; await selectDataset(state.dataset!.id); setAxis(axis); setIndex(index); },
    status,
    closedLasso: () => (state.lasso.closed ? state.lasso.outline() : null),
    clearLasso,
    setIndex,
    sliceLook: (attribute) => {
      const p = state.panels.find((q) => q.attribute === attribute)!;
      return { ...p.window, colormap: p.colormap };
    },
    convention,
  });
  attach3dInput();
  setTool('livewire');
  const saved = viewInUrl();
  const again = saved && r.datasets.some((d) => d.id === saved.dataset);
  await selectDataset(again ? saved.dataset : r.datasets[0].id);
  if (again) { applyView(saved); await loadSlice(); }
  await refreshSessions();
}

// For the end-to-end test and for scripting from the console.
(window as unknown as { studio: unknown }).studio = {
  state,
  pixelToClient(attribute: string, x: number, y: number): Point {
    const p = state.panels.find((q) => q.attribute === attribute) ?? state.panels[0];
    const c = pixelToCanvas(state.view, p.canvas.width, p.canvas.height, { x, y });
    const r = p.canvas.getBoundingClientRect();
    return { x: r.left + (c.x * r.width) / p.canvas.width, y: r.top + (c.y * r.height) / p.canvas.height };
  },
  setIndex,
  setAxis,
  setTool,
  redraw: drawAll,
  crosshair: planes.crosshair,
  lasso3d: (points: Point[]) => { state.lasso3d = points; overlay3d(); },
};

void attempt('starting the studio', main);
