// Derived attributes from the UI (§3.2): gradient magnitude, occlusion, adaptive local
// statistics and size, computed by the server as background jobs (docs/http-api.md,
// "Derived attributes") with a progress bar and Cancel each; a finished job's attributes
// join the dataset, and the studio reloads it (slice panels, attribute pickers, the
// combined editor's scores).

import { getJson, sendJson } from './api';
import { DeriveJob, KINDS, finished, namesOf, specOf } from './derive-model';
import * as studio from './studio';

const jobs = new Map<string, DeriveJob>();
let polling = false;

const el = <T extends HTMLElement>(tag: string, props: Partial<T> = {}): T => Object.assign(document.createElement(tag) as T, props);
const pane = el<HTMLDivElement>('div', { id: 'derive-pane' });
pane.innerHTML = `
  <div class="controls">
    <label>kind <select id="dv-kind">${Object.keys(KINDS).map((k) => `<option>${k}</option>`).join('')}</select></label>
    <label title="key=value pairs; empty: the defaults">parameters <input id="dv-params" size="24" /></label>
    <label>from <select id="dv-source"></select></label>
    <label title="optional: publish the results under these names (comma-separated, one per result)">save as <input id="dv-names" size="14" placeholder="(its own names)" /></label>
    <div class="row"><button id="dv-start">Derive</button></div>
  </div>
  <div class="jobs" id="dv-jobs"></div>`;

const $ = <T extends HTMLElement>(id: string) => pane.querySelector<T>(`#${id}`)!;

function renderJobs(): void {
  const host = $('dv-jobs');
  host.innerHTML = '';
  for (const j of [...jobs.values()].reverse()) {
    const row = el<HTMLDivElement>('div', { className: 'job' });
    row.dataset.job = j.id;
    row.dataset.state = j.state;
    const what = el<HTMLSpanElement>('span', { textContent: `${j.spec} (${j.source} → ${j.attributes.join(', ')})` });
    const bar = el<HTMLProgressElement>('progress', { max: 1, value: j.progress });
    const state = el<HTMLSpanElement>('span', { className: 'state', textContent: j.state });
    const info = el<HTMLSpanElement>('span', {
      className: 'voxels',
      textContent: j.state === 'failed' ? j.error ?? '' : `${j.stage} ${(j.elapsed_ms / 1000).toFixed(1)} s`,
    });
    row.append(what, bar, state, info);
    if (!finished(j)) {
      const cancel = el<HTMLButtonElement>('button', { textContent: 'Cancel' });
      cancel.onclick = () => void sendJson<DeriveJob>('DELETE', `/api/derive/${j.id}`).then(update);
      row.append(cancel);
    }
    host.append(row);
  }
}

function update(j: DeriveJob): void {
  const before = jobs.get(j.id);
  jobs.set(j.id, j);
  renderJobs();
  if (j.state === 'done' && before?.state !== 'done') {
    studio.status(`derived ${j.attributes.join(', ')} from ${j.source} in ${(j.elapsed_ms / 1000).toFixed(1)} s`);
    void studio.reloadDataset();
  } else if (j.state === 'failed' && before?.state !== 'failed') {
    studio.status(`deriving ${j.spec} failed: ${j.error}`, 'error');
  }
}

async function poll(): Promise<void> {
  if (polling) return;
  polling = true;
  try {
    while ([...jobs.values()].some((j) => !finished(j))) {
      await new Promise((r) => setTimeout(r, 250));
      for (const j of [...jobs.values()].filter((x) => !finished(x))) update(await getJson<DeriveJob>(`/api/derive/${j.id}`));
    }
  } finally {
    polling = false;
  }
}

async function start(): Promise<void> {
  const spec = specOf($<HTMLSelectElement>('dv-kind').value, $<HTMLInputElement>('dv-params').value);
  const j = await sendJson<DeriveJob>('POST', `${studio.datasetPath()}/derive`,
    { spec, source: $<HTMLSelectElement>('dv-source').value, names: namesOf($<HTMLInputElement>('dv-names').value) });
  update(j);
  studio.status(`deriving ${spec}…`, 'busy');
  await poll();
}

$<HTMLSelectElement>('dv-kind').onchange = () => { $<HTMLInputElement>('dv-params').placeholder = KINDS[$<HTMLSelectElement>('dv-kind').value]; };
$<HTMLSelectElement>('dv-kind').dispatchEvent(new Event('change'));
$('dv-start').onclick = () => void start().catch((e: Error) => studio.status(`derive: ${e.message}`, 'error'));

studio.on('dataset', () => {
  const d = studio.current().dataset!;
  const s = $<HTMLSelectElement>('dv-source'), keep = s.value;
  s.innerHTML = '';
  for (const a of d.attributes) s.add(new Option(a.name, a.name));
  s.value = d.attributes.some((a) => a.name === keep) ? keep : d.context;
});
studio.addParamTab('Derive', pane);
