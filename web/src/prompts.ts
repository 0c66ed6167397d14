// Corrective prompts (docs/guideme.md "Corrective prompts"): after Extract, more prompts
// refine the selected group, as interactive segmentation tools have them: the closed slice
// lasso (live-wire or freehand) as an include or an exclude lasso, or a stroke brushed on
// the slice, on any slice of any axis. The server keeps the group's GuideME session
// (POST /api/datasets/{id}/groups/{g}/prompts); undo takes a prompt back.

import { Groups, overwrite, sendJson } from './api';
import { thinFreehand } from './lasso';
import * as studio from './studio';

interface PromptAnswer extends Groups { label: number; voxels: number; prompts: number; warnings: string[]; elapsed_ms: number; }
type Kind = 'include' | 'exclude';

function fieldset(): HTMLFieldSetElement {
  const f = document.createElement('fieldset');
  f.id = 'prompt-tools';
  f.innerHTML = `<legend>Correct the GuideME group</legend>
    <div class="row"><button id="prompt-include" title="the closed lasso outlines more of the feature (I)">Include lasso</button>
      <button id="prompt-exclude" title="the closed lasso outlines what is not the feature (O)">Exclude lasso</button></div>
    <div class="row">stroke <select id="stroke-kind"><option>include</option><option>exclude</option></select>
      r <input id="stroke-radius" type="number" min="0" max="64" value="2" style="width:3em" />
      <span id="prompt-target"></span></div>`;
  return f;
}

const value = (id: string) => (document.getElementById(id) as HTMLInputElement | HTMLSelectElement).value;

// The selected group when corrective prompts can refine it, else an error saying why.
function target(): number {
  const st = studio.current();
  const g = st.groups?.groups.find((x) => x.id === st.selected);
  if (!g) throw new Error('select a group extracted with GuideME first');
  if (!g.prompts) throw new Error(`group ${g.id} ("${g.name}") was not extracted by GuideME in this run: extract it first`);
  return g.id;
}

// Pixels, without the doubled points where live-wire segments meet (they would read as a
// lasso crossing itself).
const pixelsOf = (points: studio.Pt[]): [number, number][] => thinFreehand(points, 1).map((p) => [p.x, p.y]);

export async function sendPrompt(kind: Kind, shape: 'lasso' | 'stroke', points: [number, number][], radius?: number): Promise<PromptAnswer> {
  const id = target();
  const st = studio.current();
  studio.status(`${kind} ${shape} on group ${id}…`, 'busy');
  const a = await sendJson<PromptAnswer>('POST', `${studio.datasetPath()}/groups/${id}/prompts`, {
    kind, shape, axis: st.axis, index: st.index, points, overwrite: overwrite(), ...(radius === undefined ? {} : { radius }),
  });
  const done = `${kind} ${shape}: group ${id} has ${a.voxels} voxels after ${a.prompts - 1} correction(s) (${a.elapsed_ms.toFixed(0)} ms)`;
  // A result the sanity checks doubt is not reported as a success.
  if (a.warnings.length) studio.status(`${done}. Check it: ${a.warnings.join('; ')}`, 'error');
  else studio.status(done);
  await studio.refresh(a);
  return a;
}

async function run(what: string, f: () => Promise<unknown>): Promise<void> {
  try { await f(); } catch (e) { studio.status(`${what} failed: ${(e as Error).message}`, 'error'); }
}

function lassoPrompt(kind: Kind): void {
  void run(`${kind} lasso`, async () => {
    const outline = studio.closedLasso();
    if (!outline) throw new Error('close a lasso on the slice first (live-wire or freehand)');
    await sendPrompt(kind, 'lasso', pixelsOf(outline));
    studio.clearLasso();
  });
}

function init(): void {
  const side = document.getElementById('side')!;
  const first = side.querySelector('fieldset');
  side.insertBefore(fieldset(), first?.nextSibling ?? null);
  document.getElementById('prompt-include')!.onclick = () => lassoPrompt('include');
  document.getElementById('prompt-exclude')!.onclick = () => lassoPrompt('exclude');
  const show = () => {
    const st = studio.current();
    const g = st.groups?.groups.find((x) => x.id === st.selected);
    document.getElementById('prompt-target')!.textContent = g?.prompts ? `→ group ${g.id}` : '(no GuideME group selected)';
  };
  studio.on('groups', show);
  studio.addKey('i', () => lassoPrompt('include'));
  studio.addKey('o', () => lassoPrompt('exclude'));
  const brush = studio.addStrokeTool('stroke',
    'corrective stroke: brush what is (include) or is not (exclude) the selected GuideME group', 'Stroke', 't',
    (stroke) => {
      const px = pixelsOf(stroke);
      void run('stroke', () => sendPrompt(value('stroke-kind') as Kind, 'stroke', px, Number(value('stroke-radius'))));
    });
  studio.addSliceOverlay((ctx, toCanvas, scale) => {
    if (brush.drawn().length < 1) return;
    ctx.strokeStyle = value('stroke-kind') === 'exclude' ? '#ff5a5a' : '#4af2a1';
    ctx.lineWidth = Math.max(2, (2 * Number(value('stroke-radius')) + 1) * scale);
    ctx.lineCap = 'round';
    ctx.globalAlpha = 0.6;
    studio.tracePath(ctx, toCanvas, brush.drawn());
    ctx.stroke();
    ctx.globalAlpha = 1;
  });
}

init();
