// Sample selection on the slice panels (§4.3.1): a lasso and the magic wand (brush size, K,
// T), modes new / add / remove. The server keeps the selection (POST /samples) and answers
// with the samples' PCP layer, which the HDTF editor draws at once.

import { getBitmap, query, sendJson } from './api';
import { thinFreehand } from './lasso';
import * as studio from './studio';
import { PcpJson } from './pcp';

export interface SamplesAnswer {
  count: number;
  slices: { axis: string; index: number; pixels: number }[];
  pcp: PcpJson | null;
}

export const samples = { latest: null as SamplesAnswer | null };
const listeners: Array<(s: SamplesAnswer) => void> = [];
export function onSamples(f: (s: SamplesAnswer) => void): void { listeners.push(f); }

let overlay: ImageBitmap | undefined;

function fieldset(): HTMLFieldSetElement {
  const f = document.createElement('fieldset');
  f.id = 'samples-tools';
  f.innerHTML = `<legend>Samples (§4.3.1)</legend>
    <div class="row">mode <select id="sample-mode"><option>new</option><option>add</option><option>remove</option></select>
      <span id="sample-count">no samples</span> <button id="sample-clear">Clear</button></div>
    <div class="row" title="magic wand: brush radius, conductivity K (eq. 4.3), iterations T">
      wand r <input id="wand-radius" type="number" min="0" max="20" value="2" style="width:3em" />
      K <input id="wand-k" type="number" min="1" max="255" value="30" style="width:3.5em" />
      T <input id="wand-t" type="number" min="1" max="2000" value="100" style="width:4em" /></div>`;
  return f;
}

const num = (id: string) => Number((document.getElementById(id) as HTMLInputElement).value);

async function loadOverlay(): Promise<void> {
  const st = studio.current();
  if (!st.dataset) return;
  const r = await getBitmap(`${studio.datasetPath()}/samples/slice?${query({ axis: st.axis, index: st.index, n: samples.latest?.count ?? 0 })}`);
  overlay = r.bitmap;
  studio.redraw();
}

function publish(a: SamplesAnswer): void {
  samples.latest = a;
  document.getElementById('sample-count')!.textContent = `${a.count} samples on ${a.slices.length} slice(s)`;
  for (const f of listeners) f(a);
  void loadOverlay();
}

export async function select(body: Record<string, unknown>): Promise<SamplesAnswer> {
  const st = studio.current();
  const mode = (document.getElementById('sample-mode') as HTMLSelectElement).value;
  const a = await sendJson<SamplesAnswer>('POST', `${studio.datasetPath()}/samples`, { axis: st.axis, index: st.index, mode, ...body });
  publish(a);
  studio.status(`${a.count} samples selected`);
  return a;
}

async function run(what: string, f: () => Promise<unknown>): Promise<void> {
  try { await f(); } catch (e) { studio.status(`${what} failed: ${(e as Error).message}`, 'error'); }
}

function init(): void {
  const side = document.getElementById('side')!;
  side.insertBefore(fieldset(), side.children[1] ?? null);
  document.getElementById('sample-clear')!.onclick = () => void run('clearing the samples', async () => {
    publish(await sendJson<SamplesAnswer>('DELETE', `${studio.datasetPath()}/samples`));
  });
  const lasso = studio.addStrokeTool('samples', 'sample lasso: draw around the voxels to sample', 'Samples', 's', (stroke) => {
    const polygon = thinFreehand(stroke, 1).map((q) => [q.x, q.y]);
    if (polygon.length >= 3) void run('sample lasso', () => select({ tool: 'lasso', polygon }));
  });
  const wand = studio.addStrokeTool('wand', 'magic wand: brush over the feature; the seeds diffuse up to its edges (eq. 4.3)',
    'Wand', 'a', (stroke) => {
      const px = stroke.map((q) => [Math.floor(q.x), Math.floor(q.y)]);
      void run('magic wand', () => select({ tool: 'wand', stroke: px, radius: num('wand-radius'), K: num('wand-k'), T: num('wand-t') }));
    });
  studio.addSliceOverlay((ctx, toCanvas, _scale, put) => {
    const st = studio.current();
    if (overlay && st.dataset) put(overlay, 0.45);
    const stroke = lasso.drawn().length ? lasso.drawn() : wand.drawn();
    if (stroke.length > 1) {
      ctx.strokeStyle = '#ffd91a';
      ctx.lineWidth = 1.5;
      studio.tracePath(ctx, toCanvas, stroke);
      ctx.stroke();
    }
  });
  studio.on('slice', () => void run('sample overlay', loadOverlay));
  studio.on('dataset', () => { samples.latest = null; void run('samples', async () => publish(await sendJson<SamplesAnswer>('DELETE', `${studio.datasetPath()}/samples`))); });
}

init();
