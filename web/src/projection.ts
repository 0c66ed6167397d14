// The projection view (§4.6.3): the samples' FastMap scatter with the GMM's Gaussian TF
// widgets (k settable), which the user drags (move), Shift+drags (rotate) and scales with
// the wheel; a checkbox per component keeps or drops it, and the switch chooses which TF
// the sample feature holds: the HDTF or the Gaussian TF.

import { sendJson } from './api';
import { FEATURE, putHdtf, sampleFeature } from './hdtf';
import { Mat2, ellipseOf, transformCovariance } from './pcp';
import * as studio from './studio';

interface GaussWidget { group: number; shape: 'gaussian'; mean: [number, number]; covariance: Mat2; cutoff?: number; color?: number[]; opacity?: number; }
interface ProjectedJson {
  mvtf_tf: 1; kind: 'projected'; attributes: string[]; projection: unknown;
  space: { u: [number, number]; v: [number, number] };
  groups: { id: number; name: string; color: [number, number, number] }[];
  widgets: GaussWidget[];
}
interface GmmAnswer { tf: ProjectedJson; points: [number, number][]; components: { group: number; weight: number }[]; samples: number; covered: number; }

const FIRST_ID = 20;
const W = 460, H = 300;
const pv = {
  answer: null as GmmAnswer | null,
  keep: new Set<number>(),
  drag: null as { widget: number; start: [number, number]; mean: [number, number]; cov: Mat2; rotate: boolean } | null,
};

const el = <T extends HTMLElement>(tag: string, props: Partial<T> = {}): T => Object.assign(document.createElement(tag) as T, props);
const pane = el<HTMLDivElement>('div', { id: 'projection-view' });
const controls = el<HTMLDivElement>('div', { className: 'controls' });
const canvas = el<HTMLCanvasElement>('canvas', { id: 'projection', width: W, height: H, title: 'drag a Gaussian: move · Shift+drag: rotate · wheel: scale' });
controls.innerHTML = `
  <div class="row"><b>Gaussian TFs</b> k <input id="gmm-k" type="number" min="1" max="16" value="3" style="width:3.5em" />
    <button id="gmm-run" title="FastMap + GMM-EM of the samples (§4.3.3)">Fit</button></div>
  <div class="row" title="which TF the feature '${FEATURE}' holds">feature:
    <label><input type="radio" name="feature-mode" value="hdtf" checked /> HDTF</label>
    <label><input type="radio" name="feature-mode" value="gmm" /> Gaussian TF</label></div>
  <ul id="gmm-components" style="list-style:none;padding:0;margin:0"></ul>`;
pane.append(controls, canvas);

function tfOf(a: GmmAnswer): ProjectedJson {
  const groups = a.tf.groups.filter((g) => pv.keep.has(g.id));
  return { ...a.tf, groups, widgets: a.tf.widgets.filter((w) => pv.keep.has(w.group)) };
}

async function apply(): Promise<void> {
  if (!pv.answer || sampleFeature.mode !== 'gmm') return;
  const tf = tfOf(pv.answer);
  if (!tf.groups.length) { studio.status('keep at least one component', 'error'); return; }
  sampleFeature.gmm = tf;
  await sampleFeature.put(tf);
}

function setMode(mode: 'hdtf' | 'gmm'): void {
  sampleFeature.mode = mode;
  document.querySelectorAll<HTMLInputElement>('input[name=feature-mode]').forEach((r) => { r.checked = r.value === mode; });
}

// Data (u, v) <-> canvas.
function toCanvas(p: [number, number]): [number, number] {
  const s = pv.answer!.tf.space;
  return [((p[0] - s.u[0]) / (s.u[1] - s.u[0])) * W, H - ((p[1] - s.v[0]) / (s.v[1] - s.v[0])) * H];
}
function toData(x: number, y: number): [number, number] {
  const s = pv.answer!.tf.space;
  return [s.u[0] + (x / W) * (s.u[1] - s.u[0]), s.v[0] + ((H - y) / H) * (s.v[1] - s.v[0])];
}

function mahalanobis(w: GaussWidget, p: [number, number]): number {
  const [[a, b], [, d]] = w.covariance;
  const det = a * d - b * b;
  const dx = p[0] - w.mean[0], dy = p[1] - w.mean[1];
  return Math.sqrt((d * dx * dx - 2 * b * dx * dy + a * dy * dy) / det);
}

function draw(): void {
  const ctx = canvas.getContext('2d')!;
  ctx.fillStyle = '#0d0f13';
  ctx.fillRect(0, 0, W, H);
  const a = pv.answer;
  if (!a) { ctx.fillStyle = '#888'; ctx.fillText('select samples, then Fit', 12, 20); return; }
  ctx.fillStyle = 'rgba(255,217,26,0.55)';
  for (const p of a.points) { const [x, y] = toCanvas(p); ctx.fillRect(x - 1, y - 1, 2, 2); }
  const s = a.tf.space;
  const sx = W / (s.u[1] - s.u[0]), sy = H / (s.v[1] - s.v[0]);
  a.tf.widgets.forEach((w) => {
    const g = a.tf.groups.find((q) => q.id === w.group)!;
    const e = ellipseOf(w.covariance);
    const [cx, cy] = toCanvas(w.mean);
    const colour = `rgb(${g.color.map((c) => Math.round(c * 255)).join(',')})`;
    ctx.strokeStyle = colour;
    ctx.globalAlpha = pv.keep.has(w.group) ? 1 : 0.3;
    for (const [m, dash] of [[1, []], [w.cutoff ?? 3, [4, 4]]] as [number, number[]][]) {
      ctx.setLineDash(dash);
      ctx.lineWidth = m === 1 ? 2 : 1;
      ctx.beginPath();
      for (let t = 0; t <= 64; t++) {
        const th = (2 * Math.PI * t) / 64;
        const ux = m * (e.r1 * Math.cos(th) * Math.cos(e.angle) - e.r2 * Math.sin(th) * Math.sin(e.angle));
        const uy = m * (e.r1 * Math.cos(th) * Math.sin(e.angle) + e.r2 * Math.sin(th) * Math.cos(e.angle));
        const x = cx + ux * sx, y = cy - uy * sy;
        if (t) ctx.lineTo(x, y); else ctx.moveTo(x, y);
      }
      ctx.stroke();
    }
    ctx.setLineDash([]);
    ctx.fillStyle = colour;
    ctx.fillText(g.name, cx + 4, cy - 4);
    ctx.globalAlpha = 1;
  });
}

function listComponents(): void {
  const ul = document.getElementById('gmm-components')!;
  ul.innerHTML = '';
  for (const c of pv.answer?.components ?? []) {
    const g = pv.answer!.tf.groups.find((q) => q.id === c.group)!;
    const li = el<HTMLLIElement>('li');
    const box = el<HTMLInputElement>('input', { type: 'checkbox', checked: pv.keep.has(c.group) });
    box.dataset.group = String(c.group);
    box.className = 'gmm-keep';
    box.onchange = () => { if (box.checked) pv.keep.add(c.group); else pv.keep.delete(c.group); draw(); void apply(); };
    const sw = el<HTMLSpanElement>('span', { textContent: '■ ' });
    sw.style.color = `rgb(${g.color.map((v) => Math.round(v * 255)).join(',')})`;
    li.append(box, sw, `${g.name} (group ${c.group}, weight ${c.weight.toFixed(2)})`);
    ul.append(li);
  }
}

export async function fit(k: number): Promise<GmmAnswer> {
  const d = studio.current().dataset!;
  // The locked HDTF axes are context only: left out of the projection (§4.7.2).
  const locked = new Set([...document.querySelectorAll<HTMLInputElement>('.hdtf-lock')].filter((i) => i.checked).map((i) => i.dataset.axis!));
  const attributes = d.attributes.map((a) => a.name).filter((n) => !locked.has(n));
  const a = await sendJson<GmmAnswer>('POST', `${studio.datasetPath()}/samples/gmm`, { k, attributes, first_id: FIRST_ID });
  pv.answer = a;
  sampleFeature.covered = a.covered;
  pv.keep = new Set(a.tf.groups.map((g) => g.id));
  listComponents();
  draw();
  return a;
}

function point(e: MouseEvent): [number, number] {
  const b = canvas.getBoundingClientRect();
  return toData(((e.clientX - b.left) * W) / b.width, ((e.clientY - b.top) * H) / b.height);
}

function widgetAt(p: [number, number]): number {
  const ws = pv.answer?.tf.widgets ?? [];
  let best = -1, m = 1;
  ws.forEach((w, i) => { const d = mahalanobis(w, p); if (d <= m) { m = d; best = i; } });
  return best;
}

function init(): void {
  studio.addParamTab('Projection', pane, draw);
  document.getElementById('gmm-run')!.onclick = () => void fit(Number((document.getElementById('gmm-k') as HTMLInputElement).value))
    .then(() => { setMode('gmm'); return apply(); })
    .catch((e) => studio.status(`Gaussian TFs failed: ${(e as Error).message}`, 'error'));
  document.querySelectorAll<HTMLInputElement>('input[name=feature-mode]').forEach((r) => {
    r.onchange = () => {
      if (!r.checked) return;
      if (r.value === 'gmm') { setMode('gmm'); void apply(); } else void putHdtf();
    };
  });
  document.addEventListener('mvtf-feature-mode', () => setMode(sampleFeature.mode));
  canvas.onmousedown = (e) => {
    if (!pv.answer) return;
    const p = point(e);
    const i = widgetAt(p);
    if (i < 0) return;
    const w = pv.answer.tf.widgets[i];
    pv.drag = { widget: i, start: p, mean: [...w.mean] as [number, number], cov: w.covariance, rotate: e.shiftKey };
  };
  canvas.onmousemove = (e) => {
    const d = pv.drag;
    if (!d || !pv.answer) return;
    const p = point(e), w = pv.answer.tf.widgets[d.widget];
    if (d.rotate) {
      const a0 = Math.atan2(d.start[1] - d.mean[1], d.start[0] - d.mean[0]), a1 = Math.atan2(p[1] - d.mean[1], p[0] - d.mean[0]);
      w.covariance = transformCovariance(d.cov, a1 - a0, 1);
    } else {
      w.mean = [d.mean[0] + p[0] - d.start[0], d.mean[1] + p[1] - d.start[1]];
    }
    draw();
    setMode('gmm');
    void apply();
  };
  window.addEventListener('mouseup', () => { pv.drag = null; });
  canvas.addEventListener('wheel', (e) => {
    if (!pv.answer) return;
    const i = widgetAt(point(e));
    if (i < 0) return;
    e.preventDefault();
    const w = pv.answer.tf.widgets[i];
    w.covariance = transformCovariance(w.covariance, 0, e.deltaY < 0 ? 1.1 : 1 / 1.1);
    draw();
    setMode('gmm');
    void apply();
  }, { passive: false });
  studio.on('dataset', () => { pv.answer = null; listComponents(); draw(); });
}

init();
