// The combined 2D+1D editor (§3.1.3): the joint histogram (log-scaled) of a primary ×
// secondary attribute pair with 2D widgets (rectangle, ellipse, triangle, lasso, each with
// a fall-off); the selected widget shows the 1D histogram of its tertiary attribute over
// the voxels it selects (C_j, eq. 3.1) with its 1D TF, edited by dragging boxes; the
// tertiary picker lists the attributes by their combination score (§3.1.2, eq. 3.3).
// The result is a CombinedTF (TF JSON) put as the feature "combined" (studio.putFeature),
// so slices, 3D view, groups and Dice follow like for any TF.

import { getJson, query, sendJson } from './api';
import './combined.css';
import {
  CombinedTf, Range2D, ShapeKind, Vec2, canvasToValue, hexColor, histogramImage, hitEntry, logScale, outline,
  parseHex, passAll, polygonFromPoints, shapeFromDrag, tertiaryOpacity, tfForServer, translate, valueToCanvas,
  withBox,
} from './combined-model';
import * as studio from './studio';

export const FEATURE = 'combined';
const SIDE = 300;               // joint histogram canvas
const TW = 380, TH = 150;       // tertiary histogram canvas
const BINS = 128;               // histogram bins (the TF itself classifies at 256)
const PALETTE: [number, number, number][] = [
  [0.6, 0.3, 0.9], [0.9, 0.15, 0.15], [0.1, 0.8, 0.9], [0.2, 0.8, 0.2], [1, 0.85, 0.2], [1, 0.5, 0.1], [0.9, 0.4, 0.8],
];

interface Joint { x: string; y: string; x_range: Vec2; y_range: Vec2; bins: number; counts: number[]; max: number; }
interface Tertiary { entry: number; attribute: string; range: Vec2; bins: number; counts: number[]; max: number; selected: number; }
interface Score { name: string; score: number; correlation: number; normalized_entropy: number; entropy: number; }

type Tool = 'select' | ShapeKind;

const ed = {
  tf: null as CombinedTf | null,
  selected: -1,
  tool: 'rectangle' as Tool,
  joint: null as Joint | null,
  image: null as HTMLCanvasElement | null,
  tertiary: null as Tertiary | null,
  scores: [] as Score[],
  drag: null as null | { kind: 'shape' | 'move' | 'lasso'; start: Vec2; last: Vec2; points: Vec2[] },
  tdrag: null as null | { start: number; last: number; add: boolean },
  applied: 0,  // answers of the feature PUT
  pending: 0,  // applies not answered yet: the server holds the editor's TF when 0 (tests wait on it)
  chosen: false,  // the user picked the primary/secondary pair
};

const el = <T extends HTMLElement>(tag: string, props: Partial<T> = {}): T => Object.assign(document.createElement(tag) as T, props);
const pane = el<HTMLDivElement>('div', { id: 'combined-editor' });
pane.innerHTML = `
  <div class="controls">
    <div class="row"><b>2D</b> <select id="cb-primary" title="primary (x)"></select> × <select id="cb-secondary" title="secondary (y)"></select></div>
    <div class="row" id="cb-tools">
      <button data-tool="select" title="select and move a widget">Select</button><button data-tool="rectangle">Rect</button><button data-tool="ellipse">Ellipse</button><button data-tool="triangle">Tri</button><button data-tool="polygon" title="lasso">Lasso</button>
    </div>
    <fieldset id="cb-widget" disabled>
      <legend>widget</legend>
      <div class="row">group <input id="cb-group" type="number" min="1" max="65535" style="width:60px" /> <input id="cb-name" size="10" /> <input id="cb-color" type="color" /></div>
      <label>opacity <input id="cb-opacity" type="range" min="0.05" max="1" step="0.05" /></label>
      <label>fall-off <input id="cb-falloff" type="range" min="0" max="1" step="0.05" /></label>
      <label>tertiary <select id="cb-tertiary" title="by combination score (§3.1.2)"></select></label>
      <div class="row"><button id="cb-duplicate" title="the same 2D widget with its own tertiary TF (eq. 3.2's W_i ⊂ C_j)">Duplicate</button><button id="cb-delete">Delete</button></div>
    </fieldset>
    <div id="cb-info" class="voxels"></div>
  </div>
  <canvas id="cb-joint" width="${SIDE}" height="${SIDE}" title="drag: draw a widget · Select: click a widget, drag to move it"></canvas>
  <div class="cb-right">
    <div class="row"><span id="cb-tertiary-title">select a widget</span> <button id="cb-pass" title="the tertiary TF passes all of C_j">Pass all</button></div>
    <canvas id="cb-tertiary-hist" width="${TW}" height="${TH}" title="drag: the tertiary TF's box · Shift+drag: add a box"></canvas>
    <table id="cb-scores"><thead><tr><th>tertiary</th><th>score</th><th>|R|</th><th>E (bits)</th></tr></thead><tbody></tbody></table>
  </div>`;

const $ = <T extends HTMLElement>(id: string) => pane.querySelector<T>(`#${id}`)!;
const joint = $<HTMLCanvasElement>('cb-joint');
const thist = $<HTMLCanvasElement>('cb-tertiary-hist');

function range2d(): Range2D | null { return ed.joint ? { x: ed.joint.x_range, y: ed.joint.y_range } : null; }
function attributeNames(): string[] { return studio.current().dataset?.attributes.map((a) => a.name) ?? []; }

// ---------------------------------------------------------------- data from the server

async function loadJoint(): Promise<void> {
  const x = $<HTMLSelectElement>('cb-primary').value, y = $<HTMLSelectElement>('cb-secondary').value;
  if (!x || !y) return;
  const j = await getJson<Joint>(`${studio.datasetPath()}/histogram2d?${query({ x, y, bins: BINS })}`);
  const img = el<HTMLCanvasElement>('canvas', { width: j.bins, height: j.bins });
  img.getContext('2d')!.putImageData(new ImageData(histogramImage(j.counts, j.bins, j.max), j.bins, j.bins), 0, 0);
  ed.joint = j;
  ed.image = img;
  drawJoint();
}

async function loadScores(): Promise<void> {
  const primary = $<HTMLSelectElement>('cb-primary').value, secondary = $<HTMLSelectElement>('cb-secondary').value;
  ed.scores = [];
  if (attributeNames().length >= 3 && primary !== secondary)
    ed.scores = (await getJson<{ scores: Score[] }>(`${studio.datasetPath()}/combined/scores?${query({ primary, secondary, a: 0.4 })}`)).scores;
  const body = pane.querySelector('#cb-scores tbody')!;
  body.innerHTML = '';
  for (const s of ed.scores) {
    const tr = el<HTMLTableRowElement>('tr');
    tr.innerHTML = `<td>${s.name}</td><td>${s.score.toFixed(3)}</td><td>${Math.abs(s.correlation).toFixed(3)}</td><td>${s.entropy.toFixed(2)}</td>`;
    body.append(tr);
  }
  fillTertiarySelect();
}

async function loadTertiary(): Promise<void> {
  const tf = ed.tf;
  if (!tf || ed.selected < 0) { ed.tertiary = null; drawTertiary(); return; }
  ed.tertiary = await sendJson<Tertiary>('POST', `${studio.datasetPath()}/combined/tertiary-histogram`,
    { tf: tfForServer(tf), entry: ed.selected, bins: BINS });
  drawTertiary();
}

async function apply(): Promise<void> {
  const tf = ed.tf;
  if (!tf) return;
  ed.pending++;
  try {
    if (!tf.entries.length) {
      if (studio.current().groups?.groups.some((g) => g.feature === FEATURE)) await studio.deleteFeature(FEATURE);
      return;
    }
    const a = await studio.putFeature(FEATURE, tfForServer(tf));
    if (a) {
      $('cb-info').textContent = `${Object.entries(a.voxels).map(([g, n]) => `group ${g}: ${n} vx`).join(' · ')} — classify ${a.times_ms.classify.toFixed(0)} ms`;
      studio.status(`feature "${FEATURE}": ${tf.entries.length} widget(s), total ${a.times_ms.total.toFixed(0)} ms`);
    }
  } finally {
    ed.pending--;
    ed.applied++;
  }
}

const run = (what: string, f: () => Promise<void>) => void f().catch((e: Error) => studio.status(`${what}: ${e.message}`, 'error'));

// ---------------------------------------------------------------- drawing

function drawJoint(): void {
  const g = joint.getContext('2d')!;
  g.fillStyle = '#000';
  g.fillRect(0, 0, SIDE, SIDE);
  const r = range2d();
  if (!r || !ed.image) return;
  g.imageSmoothingEnabled = false;
  g.drawImage(ed.image, 0, 0, SIDE, SIDE);
  const c = { width: SIDE, height: SIDE };
  const path = (pts: Vec2[], close: boolean) => {
    g.beginPath();
    pts.forEach((p, i) => { const [px, py] = valueToCanvas(r, c, p[0], p[1]); if (i) g.lineTo(px, py); else g.moveTo(px, py); });
    if (close) g.closePath();
  };
  ed.tf?.entries.forEach((e, i) => {
    path(outline(e.widget), true);
    g.fillStyle = `${hexColor(e.widget.color)}28`;
    g.fill();
    g.lineWidth = i === ed.selected ? 2.5 : 1.2;
    g.strokeStyle = i === ed.selected ? '#fff' : hexColor(e.widget.color);
    g.stroke();
  });
  const d = ed.drag;
  if (d && d.kind !== 'move') {
    const s = d.kind === 'lasso' ? polygonFromPoints(d.points) : shapeFromDrag(ed.tool as Exclude<ShapeKind, 'polygon'>, d.start, d.last);
    if (s) { path(outline(s), true); g.strokeStyle = '#ff0'; g.lineWidth = 1; g.stroke(); }
    else if (d.kind === 'lasso') { path(d.points, false); g.strokeStyle = '#ff0'; g.stroke(); }
  }
  g.fillStyle = '#ccc';
  g.font = '11px system-ui';
  g.fillText(`${ed.joint!.y} ↑`, 4, 12);
  g.fillText(`${ed.joint!.x} →`, SIDE - 70, SIDE - 4);
}

function tertiaryX(v: number): number {
  const t = ed.tertiary!;
  return ((v - t.range[0]) / (t.range[1] - t.range[0])) * TW;
}
function tertiaryValue(px: number): number {
  const t = ed.tertiary!;
  return t.range[0] + (px / TW) * (t.range[1] - t.range[0]);
}

function drawTertiary(): void {
  const g = thist.getContext('2d')!;
  g.fillStyle = '#0d0f13';
  g.fillRect(0, 0, TW, TH);
  const t = ed.tertiary, e = ed.tf && ed.selected >= 0 ? ed.tf.entries[ed.selected] : null;
  $('cb-tertiary-title').textContent = t && e ? `${t.attribute} over the widget's ${t.selected} voxels (group ${e.group})` : 'select a widget';
  if (!t || !e) return;
  const h = logScale(t.counts, t.max), w = TW / t.bins;
  g.fillStyle = '#5a8dd6';
  h.forEach((v, b) => { if (v > 0) g.fillRect(b * w, TH - v * (TH - 14), Math.max(1, w - 0.5), v * (TH - 14)); });
  // The tertiary TF's opacity, one sample per pixel column.
  g.beginPath();
  for (let px = 0; px <= TW; px++) {
    const y = TH - 2 - tertiaryOpacity(e.tertiary, tertiaryValue(px)) * (TH - 16);
    if (px) g.lineTo(px, y); else g.moveTo(px, y);
  }
  g.strokeStyle = hexColor(e.widget.color);
  g.lineWidth = 2;
  g.stroke();
  const d = ed.tdrag;
  if (d) { g.fillStyle = '#ffff0030'; g.fillRect(Math.min(d.start, d.last), 0, Math.abs(d.last - d.start), TH); }
  g.fillStyle = '#ccc';
  g.font = '11px system-ui';
  g.fillText(t.range[0].toPrecision(3), 2, 11);
  const hi = t.range[1].toPrecision(3);
  g.fillText(hi, TW - g.measureText(hi).width - 2, 11);
}

// ---------------------------------------------------------------- controls

// The user's pair while it exists; until the user picks one, the statistical space
// (mean × stddev) once derived, else the first two attributes.
function fillAttributeSelects(): void {
  const names = attributeNames();
  for (const [id, want] of [['cb-primary', ['mean', names[0]]], ['cb-secondary', ['stddev', names[1] ?? names[0]]]] as const) {
    const s = $<HTMLSelectElement>(id), keep = s.value;
    s.innerHTML = '';
    for (const n of names) s.add(new Option(n, n));
    s.value = ed.chosen && names.includes(keep) ? keep : want.find((w) => w && names.includes(w)) ?? names[0];
  }
}

function otherAttributes(): string[] {
  const p = $<HTMLSelectElement>('cb-primary').value, q = $<HTMLSelectElement>('cb-secondary').value;
  const ranked = ed.scores.map((s) => s.name);
  return [...ranked, ...attributeNames().filter((n) => n !== p && n !== q && !ranked.includes(n))];
}

function fillTertiarySelect(): void {
  const s = $<HTMLSelectElement>('cb-tertiary');
  s.innerHTML = '';
  for (const n of otherAttributes()) {
    const score = ed.scores.find((x) => x.name === n);
    s.add(new Option(score ? `${n} (${score.score.toFixed(2)})` : n, n));
  }
  const e = ed.tf && ed.selected >= 0 ? ed.tf.entries[ed.selected] : null;
  if (e) s.value = e.tertiary.attribute.name;
}

function showSelected(): void {
  const e = ed.tf && ed.selected >= 0 ? ed.tf.entries[ed.selected] : null;
  $<HTMLFieldSetElement>('cb-widget').disabled = !e;
  if (e) {
    const grp = ed.tf!.groups.find((x) => x.id === e.group)!;
    $<HTMLInputElement>('cb-group').value = String(e.group);
    $<HTMLInputElement>('cb-name').value = grp.name;
    $<HTMLInputElement>('cb-color').value = hexColor(grp.color);
    $<HTMLInputElement>('cb-opacity').value = String(e.widget.opacity);
    $<HTMLInputElement>('cb-falloff').value = String(e.widget.falloff);
    $<HTMLSelectElement>('cb-tertiary').value = e.tertiary.attribute.name;
  }
  drawJoint();
}

function select(i: number): void {
  ed.selected = i;
  showSelected();
  run('tertiary histogram', loadTertiary);
}

function freeGroupId(): number {
  const used = new Set<number>([...(ed.tf?.groups.map((g) => g.id) ?? []),
    ...(studio.current().groups?.groups.filter((g) => g.feature !== FEATURE).map((g) => g.id) ?? [])]);
  let id = 1;
  while (used.has(id)) id++;
  return id;
}

function newTf(): CombinedTf {
  return {
    mvtf_tf: 1, kind: 'combined', name: 'combined editor', bins: 256,
    primary: { name: $<HTMLSelectElement>('cb-primary').value }, secondary: { name: $<HTMLSelectElement>('cb-secondary').value },
    groups: [], entries: [],
  };
}

function addEntry(shape: ReturnType<typeof shapeFromDrag>): void {
  if (!shape) return;
  const tertiary = otherAttributes()[0];
  if (!tertiary) { studio.status('the combined editor needs a third attribute: derive one first', 'error'); return; }
  ed.tf ??= newTf();
  const id = freeGroupId();
  const color = PALETTE[(id - 1) % PALETTE.length];
  ed.tf.groups.push({ id, name: `combined ${id}`, color });
  ed.tf.entries.push({ group: id, widget: { ...shape, color, opacity: 0.8, falloff: 0.1 }, tertiary: passAll(tertiary) });
  select(ed.tf.entries.length - 1);
  run('applying the TF', apply);
}

function setTool(t: Tool): void {
  ed.tool = t;
  pane.querySelectorAll<HTMLButtonElement>('#cb-tools button').forEach((b) => b.classList.toggle('on', b.dataset.tool === t));
}

// Changes of the selected entry's group: a new id makes a new group in that id's palette
// colour, an existing id joins its group (two widgets may share one); the name and colour
// inputs edit the entry's group.
function editGroup(): void {
  const tf = ed.tf, e = tf && ed.selected >= 0 ? tf.entries[ed.selected] : null;
  if (!tf || !e) return;
  const id = Math.round(Number($<HTMLInputElement>('cb-group').value));
  if (!(id >= 1 && id <= 65535)) { studio.status('a group id is 1..65535', 'error'); return; }
  const name = $<HTMLInputElement>('cb-name').value, color = parseHex($<HTMLInputElement>('cb-color').value);
  let grp = tf.groups.find((g) => g.id === id);
  if (!grp) { grp = { id, name, color: PALETTE[(id - 1) % PALETTE.length] }; tf.groups.push(grp); } else if (id === e.group) { grp.name = name; grp.color = color; }
  e.group = id;
  e.widget.color = grp.color;
  tf.groups = tf.groups.filter((g) => tf.entries.some((x) => x.group === g.id));
  showSelected();
  run('applying the TF', apply);
}

function editWidget(): void {
  const e = ed.tf && ed.selected >= 0 ? ed.tf.entries[ed.selected] : null;
  if (!e) return;
  e.widget.opacity = Number($<HTMLInputElement>('cb-opacity').value);
  e.widget.falloff = Number($<HTMLInputElement>('cb-falloff').value);
  drawJoint();
  run('applying the TF', apply);
}

// ---------------------------------------------------------------- input

function canvasPoint(c: HTMLCanvasElement, ev: MouseEvent): Vec2 {
  const r = c.getBoundingClientRect();
  return [((ev.clientX - r.left) * c.width) / r.width, ((ev.clientY - r.top) * c.height) / r.height];
}

joint.addEventListener('mousedown', (ev) => {
  const r = range2d();
  if (!r || ev.button !== 0) return;
  const [px, py] = canvasPoint(joint, ev);
  const v = canvasToValue(r, { width: SIDE, height: SIDE }, px, py);
  if (ed.tool === 'select') {
    const i = ed.tf ? hitEntry(ed.tf, v[0], v[1]) : -1;
    if (i !== ed.selected) select(i);
    if (i >= 0) ed.drag = { kind: 'move', start: v, last: v, points: [] };
    return;
  }
  ed.drag = { kind: ed.tool === 'polygon' ? 'lasso' : 'shape', start: v, last: v, points: [v] };
});
window.addEventListener('mousemove', (ev) => {
  const d = ed.drag, r = range2d();
  if (!d || !r) return;
  const [px, py] = canvasPoint(joint, ev);
  const v = canvasToValue(r, { width: SIDE, height: SIDE }, px, py);
  if (d.kind === 'move' && ed.tf && ed.selected >= 0) {
    const e = ed.tf.entries[ed.selected];
    e.widget = translate(e.widget, v[0] - d.last[0], v[1] - d.last[1]);
    run('applying the TF', apply);  // coalesced: the latest TF goes when the last PUT answers
  }
  if (d.kind === 'lasso') d.points.push(v);
  d.last = v;
  drawJoint();
});
window.addEventListener('mouseup', () => {
  const d = ed.drag;
  ed.drag = null;
  if (!d) return;
  if (d.kind === 'move') { if (d.last !== d.start) run('tertiary histogram', loadTertiary); return; }
  addEntry(d.kind === 'lasso' ? polygonFromPoints(d.points) : shapeFromDrag(ed.tool as Exclude<ShapeKind, 'polygon'>, d.start, d.last));
  drawJoint();
});

thist.addEventListener('mousedown', (ev) => {
  if (!ed.tertiary || ev.button !== 0) return;
  const x = canvasPoint(thist, ev)[0];
  ed.tdrag = { start: x, last: x, add: ev.shiftKey };
});
thist.addEventListener('mousemove', (ev) => {
  if (!ed.tdrag) return;
  ed.tdrag.last = canvasPoint(thist, ev)[0];
  drawTertiary();
});
thist.addEventListener('mouseup', (ev) => {
  const d = ed.tdrag, e = ed.tf && ed.selected >= 0 ? ed.tf.entries[ed.selected] : null;
  ed.tdrag = null;
  if (!d || !e) return;
  d.last = canvasPoint(thist, ev)[0];
  if (Math.abs(d.last - d.start) < 2) { drawTertiary(); return; }
  e.tertiary = withBox(e.tertiary, tertiaryValue(d.start), tertiaryValue(d.last), d.add);
  drawTertiary();
  run('applying the TF', apply);
});

pane.querySelectorAll<HTMLButtonElement>('#cb-tools button').forEach((b) => { b.onclick = () => setTool(b.dataset.tool as Tool); });
for (const id of ['cb-primary', 'cb-secondary'])
  $<HTMLSelectElement>(id).onchange = () => {
    // A new 2D space: the widgets were drawn in the old one's value units.
    ed.chosen = true;
    ed.tf = null;
    ed.selected = -1;
    run('applying the TF', apply);
    run('joint histogram', loadJoint);
    run('scores', loadScores);
    showSelected();
    drawTertiary();
  };
$<HTMLInputElement>('cb-group').onchange = editGroup;
$<HTMLInputElement>('cb-name').onchange = editGroup;
$<HTMLInputElement>('cb-color').onchange = editGroup;
$<HTMLInputElement>('cb-opacity').onchange = editWidget;
$<HTMLInputElement>('cb-falloff').onchange = editWidget;
$<HTMLSelectElement>('cb-tertiary').onchange = () => {
  const e = ed.tf && ed.selected >= 0 ? ed.tf.entries[ed.selected] : null;
  if (!e) return;
  e.tertiary = passAll($<HTMLSelectElement>('cb-tertiary').value);
  run('tertiary histogram', loadTertiary);
  run('applying the TF', apply);
};
$('cb-pass').onclick = () => {
  const e = ed.tf && ed.selected >= 0 ? ed.tf.entries[ed.selected] : null;
  if (!e) return;
  e.tertiary = passAll(e.tertiary.attribute.name);
  drawTertiary();
  run('applying the TF', apply);
};
$('cb-duplicate').onclick = () => {
  const tf = ed.tf, e = tf && ed.selected >= 0 ? tf.entries[ed.selected] : null;
  if (!tf || !e) return;
  const id = freeGroupId(), color = PALETTE[(id - 1) % PALETTE.length];
  tf.groups.push({ id, name: `combined ${id}`, color });
  tf.entries.push({ group: id, widget: { ...structuredClone(e.widget), color }, tertiary: structuredClone(e.tertiary) });
  select(tf.entries.length - 1);
  run('applying the TF', apply);
};
$('cb-delete').onclick = () => {
  const tf = ed.tf;
  if (!tf || ed.selected < 0) return;
  tf.entries.splice(ed.selected, 1);
  tf.groups = tf.groups.filter((g) => tf.entries.some((x) => x.group === g.id));
  select(-1);
  run('applying the TF', apply);
};

function datasetChanged(): void {
  const names = attributeNames();
  const tf = ed.tf;
  // Derived attributes keep the editor's TF; another dataset (or a lost attribute) resets it.
  if (tf && !(names.includes(tf.primary.name) && names.includes(tf.secondary.name) &&
      tf.entries.every((e) => names.includes(e.tertiary.attribute.name)))) { ed.tf = null; ed.selected = -1; }
  fillAttributeSelects();
  if (ed.tf) { $<HTMLSelectElement>('cb-primary').value = ed.tf.primary.name; $<HTMLSelectElement>('cb-secondary').value = ed.tf.secondary.name; }
  showSelected();
  run('joint histogram', loadJoint);
  run('scores', loadScores);
  run('tertiary histogram', loadTertiary);
}

// Undo, redo and a session load change the feature on the server, not here: the editor
// takes the server's "combined" TF back (none there: the editor is empty) and its pair.
async function loadFromServer(): Promise<void> {
  const r = await getJson<{ features: { id: string; tf: CombinedTf }[] }>(`${studio.datasetPath()}/features`);
  const tf = r.features.find((f) => f.id === FEATURE)?.tf ?? null;
  const primary = $<HTMLSelectElement>('cb-primary'), secondary = $<HTMLSelectElement>('cb-secondary');
  const pairChanged = !!tf && (tf.primary.name !== primary.value || tf.secondary.name !== secondary.value);
  ed.tf = tf;
  if (tf) { primary.value = tf.primary.name; secondary.value = tf.secondary.name; ed.chosen = true; }
  select(-1);
  if (pairChanged) { run('joint histogram', loadJoint); run('scores', loadScores); }
}

setTool('rectangle');
// Histograms and scores are whole-volume passes: fetched when the tab is shown, not for a
// dataset nobody looks at in this editor.
let stale = true;
studio.addParamTab('Combined 2D+1D', pane, () => { if (stale) { stale = false; datasetChanged(); } });
studio.on('dataset', () => { if (pane.hidden) stale = true; else datasetChanged(); });
studio.on('features', () => run('reading the combined TF back', loadFromServer));

// For the end-to-end test and for scripting from the console: value-space points of the
// two canvases in page coordinates, and the editor's state.
function toClient(c: HTMLCanvasElement, px: number, py: number): { x: number; y: number } {
  const r = c.getBoundingClientRect();
  return { x: r.left + (px * r.width) / c.width, y: r.top + (py * r.height) / c.height };
}
(window as unknown as { combined: unknown }).combined = {
  state: ed,
  jointToClient(x: number, y: number) {
    const [px, py] = valueToCanvas(range2d()!, { width: SIDE, height: SIDE }, x, y);
    return toClient(joint, px, py);
  },
  tertiaryToClient(v: number) { return toClient(thist, tertiaryX(v), TH / 2); },
};
