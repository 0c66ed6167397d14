// Refinement in the spatial domain (§4.4): the 3D brush (click the 3D view: region growing
// from the picked voxels within the TF groups), the 3D lasso (the polygon Shift+drawn on
// the 3D view) and the 2D brush on a slice, each in mode new / add / remove on a segment
// group; the group manager shows TF groups and segment groups alike.

import { sendJson, Groups } from './api';
import * as studio from './studio';

interface RefineAnswer extends Groups { group: number; voxels: number; seeds: number; }

function fieldset(): HTMLFieldSetElement {
  const f = document.createElement('fieldset');
  f.id = 'refine-tools';
  f.innerHTML = `<legend>Refinement (§4.4)</legend>
    <div class="row">mode <select id="refine-mode"><option>new</option><option>add</option><option>remove</option></select>
      <span title="add/remove act on the selected group; new makes a segment group">target: selected group</span></div>
    <div class="row"><button id="refine-pick" title="3D brush: click the 3D view to grow a segment from the voxel you hit">3D brush</button>
      <button id="refine-lasso" title="3D lasso: the TF voxels inside the polygon Shift+drawn on the 3D view">3D lasso → segment</button>
      2D brush r <input id="refine-radius" type="number" min="0" max="20" value="2" style="width:3em" /></div>`;
  return f;
}

const mode = () => (document.getElementById('refine-mode') as HTMLSelectElement).value;

export async function refine(body: Record<string, unknown>): Promise<RefineAnswer> {
  const st = studio.current();
  const m = mode();
  const target = m === 'new' ? {} : { group: st.selected };
  const a = await sendJson<RefineAnswer>('POST', `${studio.datasetPath()}/refine`, { mode: m, ...target, ...body });
  studio.status(`${body.tool} ${m}: group ${a.group} has ${a.voxels} voxels (${a.seeds} seeds)`);
  await studio.refresh(a);
  return a;
}

async function run(what: string, f: () => Promise<unknown>): Promise<void> {
  try { await f(); } catch (e) { studio.status(`${what} failed: ${(e as Error).message}`, 'error'); }
}

function init(): void {
  const side = document.getElementById('side')!;
  const view = [...side.querySelectorAll('fieldset')].find((f) => f.querySelector('#view3d'));
  side.insertBefore(fieldset(), view?.nextSibling ?? null);
  const pick = document.getElementById('refine-pick')!;
  pick.onclick = () => {
    studio.viewTool.name = studio.viewTool.name === 'pick' ? '' : 'pick';
    pick.classList.toggle('on', studio.viewTool.name === 'pick');
    studio.status(studio.viewTool.name ? '3D brush: click the feature in the 3D view' : '3D brush off');
  };
  studio.addViewTool('pick', {
    title: '3D brush',
    click: (p) => void run('3D brush', () => refine({ tool: 'pick', points: [[p.x, p.y]], view: studio.current().view3d })),
  });
  document.getElementById('refine-lasso')!.onclick = () => void run('3D lasso', async () => {
    const st = studio.current();
    if (st.lasso3d.length < 3) throw new Error('Shift+draw a lasso on the 3D view first');
    await refine({ tool: 'lasso3d', polygon: st.lasso3d.map((p) => [p.x, p.y]), view: st.view3d });
  });
  const seed = studio.addStrokeTool('seed', '2D brush: paint seeds on the slice; the segment grows from them in 3D',
    'Seed brush', 'b', (stroke) => {
      const st = studio.current();
      const px = stroke.map((q) => [Math.floor(q.x), Math.floor(q.y)]);
      const radius = Number((document.getElementById('refine-radius') as HTMLInputElement).value);
      void run('2D brush', () => refine({ tool: 'brush', axis: st.axis, index: st.index, stroke: px, radius }));
    });
  studio.addSliceOverlay((ctx, toCanvas) => {
    if (seed.drawn().length < 1) return;
    ctx.strokeStyle = '#4af2a1';
    ctx.lineWidth = 3;
    studio.tracePath(ctx, toCanvas, seed.drawn());
    ctx.stroke();
  });
}

init();
