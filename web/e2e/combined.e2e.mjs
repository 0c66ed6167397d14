// End-to-end test of the combined 2D+1D editor and derived attributes (issue 9, §3.1.3,
// §3.3.1): `mvtf synth shells` at 96³ -> `mvtf serve` -> chromium through playwright-core.
//
// 1. Derive tab: statistics (stats:conf=0.1, the reference's confidence for its synthetic
//    data), occlusion (eta=1.0, its value for this noise), size from the value, and size
//    of the blobs within material 2's window of the mean (size:range=LO-HI from "mean",
//    saved as "size_mid", the range option the reference used for its MRI). Each job is
//    started from the form and polled through its progress bar until done.
// 2. Combined tab, mean × stddev (docs/tf-combinations.md's statistical space). Widgets
//    are placed from documented rules on the materials of docs/datasets.md (μ, σ of
//    materials 1, 2, 3 = 0.4/0.16, 0.6/0.11, 0.8/0.13) and from the tertiary histograms the
//    editor shows — never from the ground truth:
//    - σ_th = midway between material 2's σ and the σ of a half-half mixture of materials
//      1 and 3, sqrt((σ1² + σ3²)/2 + ((μ3 − μ1)/2)²): above it lie voxels whose
//      neighbourhood straddles a bright sphere and the fill.
//    - Material 3 (both lower spheres): a lasso covering μ ≥ (μ2 + μ3)/2 plus the mixture
//      arm μ ≥ μ2, σ ≥ σ_th. Tertiary: size. Its histogram over the lasso's voxels has
//      one peak per sphere; the fuller peak is the larger sphere (8× the volume), group 5;
//      a duplicate of the widget takes the other peak, group 6. Each box spans its peak
//      bin ± 1 bin.
//    - Material 2 inside the volume (the upper sphere): a rectangle (μ1+μ2)/2 ≤ μ ≤
//      (μ2+μ3)/2, σ ≤ σ_th. Tertiary: size_mid, whose histogram has the hull's shell
//      thickness and the sphere's radius as peaks; the box takes the fullest bin within a
//      factor 1.5 of the sphere's documented radius 0.09 N ± 1 bin. Group 4.
// 3. Dice of groups 4, 5, 6 against truth ids 4, 5, 6 via /api/.../dice: each ≥ 0.80.
// Screenshots of every view go to --out.
//
//   node e2e/combined.e2e.mjs --mvtf build/bin/mvtf --web build/web/dist --out DIR
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { arg, browser, check, log, outFolder, serve, shooter } from './harness.mjs';

const mvtf = arg('mvtf', 'build/bin/mvtf');
const web = arg('web', 'dist');
const out = outFolder();

const N = 96;
// docs/datasets.md, shells: material (μ, σ) of the fill (1), hulls/upper sphere (2), spheres (3).
const MAT = { 1: [0.4, 0.16], 2: [0.6, 0.11], 3: [0.8, 0.13] };
const UPPER_RADIUS = 0.09 * N;
const t0 = Date.now();

execFileSync(mvtf, ['synth', 'shells', '--size', String(N), '--out', path.join(out, 'data', 'shells'), '--quiet']);
log(`synth shells ${N}³ written`);
const { server, url, api } = await serve(mvtf, [path.join(out, 'data', 'shells', 'manifest.json'), '--root',
  path.join(out, 'data'), '--web', web]);
log(`studio at ${url}`);

// Peak rules on a histogram {counts, range, bins}: bin centres and the fullest bin of a set.
const centre = (h, b) => h.range[0] + ((b + 0.5) * (h.range[1] - h.range[0])) / h.bins;
const width = (h) => (h.range[1] - h.range[0]) / h.bins;
const fullest = (h, ok) => {
  let best = -1;
  h.counts.forEach((c, b) => { if (ok(b) && (best < 0 || c > h.counts[best])) best = b; });
  return best;
};
const boxOf = (h, b) => [h.range[0] + (b - 1) * width(h), h.range[0] + (b + 2) * width(h)];

const { page, close } = await browser({ width: 1720, height: 1100 });
const shot = shooter(page, out);
let failed = false;
try {
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  const editor = () => page.evaluate(() => {
    const s = window.combined.state;
    return { entries: s.tf?.entries.length ?? 0, selected: s.selected, applied: s.applied, tertiary: s.tertiary };
  });

  await page.goto(url);
  await page.waitForFunction(() => window.studio?.state.panels.length > 0 && window.studio.state.panels.every((p) => p.image));
  const { datasets } = await api('/api/datasets');
  const d = datasets[0];
  check(d.attributes.map((a) => a.name).join(',') === 'value', `dataset ${d.id} opens with its value only`);

  // ---- 1. derived attributes from the Derive tab
  await page.click('#param-tabs button[data-tab="Derive"]');
  const derive = async (kind, params, source, names, running) => {
    const before = await page.locator('#dv-jobs .job').count();
    await page.selectOption('#dv-kind', kind);
    await page.fill('#dv-params', params);
    await page.selectOption('#dv-source', source);
    await page.fill('#dv-names', names);
    const t = Date.now();
    await page.click('#dv-start');
    await page.waitForFunction((n) => document.querySelectorAll('#dv-jobs .job').length > n, before);
    if (running) {
      // The job's progress bar while it runs (if it has not finished by then).
      await page.waitForFunction(() => {
        const j = document.querySelector('#dv-jobs .job');
        return j.dataset.state === 'done' || (j.dataset.state === 'running' && j.querySelector('progress').value > 0);
      }, null, { timeout: 60000 });
      if (await page.getAttribute('#dv-jobs .job', 'data-state') === 'running') await shot(running, '#params');
    }
    await page.waitForFunction(() => document.querySelector('#dv-jobs .job')?.dataset.state !== 'queued' &&
      document.querySelector('#dv-jobs .job')?.dataset.state !== 'running', null, { timeout: 60000 });
    const state = await page.getAttribute('#dv-jobs .job', 'data-state');
    check(state === 'done', `derived ${kind}:${params} from ${source} in ${((Date.now() - t) / 1000).toFixed(1)} s`);
  };
  await derive('stats', 'conf=0.1', 'value', '', '01-derive-running');
  // The panels and pickers follow the new attributes.
  await page.waitForFunction(() => window.studio.state.dataset.attributes.some((a) => a.name === 'stddev') &&
    document.querySelector('canvas[data-attribute="stddev"]'));
  await derive('occlusion', 'eta=1.0', 'value', '');
  await derive('size', '', 'value', '');
  const lo2 = (MAT[1][0] + MAT[2][0]) / 2, hi2 = (MAT[2][0] + MAT[3][0]) / 2;
  await derive('size', `range=${lo2}-${hi2}`, 'mean', 'size_mid');
  await page.waitForFunction(() => window.studio.state.dataset.attributes.length === 6 &&
    window.studio.state.panels.length === 6 && window.studio.state.panels.every((p) => p.image));
  check(true, `attributes ${(await api(`/api/datasets/${d.id}`)).attributes.map((a) => a.name).join(', ')}`);
  await shot('01-derive-done');

  // ---- 2. the combined editor
  await page.click('#param-tabs button[data-tab="Combined 2D+1D"]');
  await page.waitForFunction(() => window.combined.state.joint?.x === 'mean' && window.combined.state.joint?.y === 'stddev');
  await page.waitForFunction(() => document.querySelectorAll('#cb-scores tbody tr').length === 4);
  const scores = await page.$$eval('#cb-scores tbody tr', (rows) => rows.map((r) => r.textContent));
  log(`tertiary scores (best first): ${scores.join(' | ')}`);
  await shot('02-combined-joint', '#params');

  const joint = await page.evaluate(() => window.combined.state.joint);
  const [xMax, yMax] = [joint.x_range[1], joint.y_range[1]];
  const mix13 = Math.sqrt((MAT[1][1] ** 2 + MAT[3][1] ** 2) / 2 + ((MAT[3][0] - MAT[1][0]) / 2) ** 2);
  const sigmaTh = (MAT[2][1] + mix13) / 2;
  log(`σ_th = ${sigmaTh.toFixed(4)}, material windows [${lo2}, ${hi2}], [${hi2}, ${xMax.toFixed(3)}]`);

  const client = (x, y) => page.evaluate(([a, b]) => window.combined.jointToClient(a, b), [x, y]);
  const tool = (t) => page.click(`#cb-tools button[data-tool="${t}"]`);
  // n answers, and none outstanding: an edit's PUT may queue behind an earlier one (a
  // group rename), and the server must hold the latest TF before it is measured.
  const waitApplied = async (n) =>
    page.waitForFunction((k) => window.combined.state.applied >= k && window.combined.state.pending === 0, n);
  const waitTertiary = async (attribute) => page.waitForFunction((a) => {
    const s = window.combined.state;
    return s.tertiary && s.selected >= 0 && s.tertiary.entry === s.selected && s.tertiary.attribute === a;
  }, attribute);
  const setGroup = async (id, name) => {
    await page.fill('#cb-group', String(id));
    await page.dispatchEvent('#cb-group', 'change');
    await page.fill('#cb-name', name);
    await page.dispatchEvent('#cb-name', 'change');
  };
  const setTertiary = async (name) => {
    await page.selectOption('#cb-tertiary', name);
    await waitTertiary(name);
  };
  const dragBox = async ([lo, hi]) => {
    const n = (await editor()).applied;
    const a = await page.evaluate((v) => window.combined.tertiaryToClient(v), lo);
    const b = await page.evaluate((v) => window.combined.tertiaryToClient(v), hi);
    await page.mouse.move(a.x, a.y);
    await page.mouse.down();
    await page.mouse.move(b.x, b.y, { steps: 5 });
    await page.mouse.up();
    await waitApplied(n + 1);
  };

  // Material 3: the L-shaped lasso, drawn point by point with the mouse (inside the canvas:
  // the top and right edges are pulled in by half a pixel's worth of value).
  const eps = [(joint.x_range[1] - joint.x_range[0]) / 600, (joint.y_range[1] - joint.y_range[0]) / 600];
  const yMin = joint.y_range[0] + eps[1];
  const lasso = [[hi2, yMin], [xMax - eps[0], yMin], [xMax - eps[0], yMax - eps[1]], [MAT[2][0], yMax - eps[1]],
    [MAT[2][0], sigmaTh], [hi2, sigmaTh]];
  await tool('polygon');
  let n = (await editor()).applied;
  const p0 = await client(...lasso[0]);
  await page.mouse.move(p0.x, p0.y);
  await page.mouse.down();
  for (const v of [...lasso.slice(1), lasso[0]]) {
    const p = await client(...v);
    await page.mouse.move(p.x, p.y, { steps: 4 });
  }
  await page.mouse.up();
  await waitApplied(n + 1);
  check((await editor()).entries === 1, 'lasso widget for material 3');
  await setTertiary('size');
  await setGroup(5, 'larger sphere');
  let t = (await editor()).tertiary;
  const fullerPeak = fullest(t, (b) => b > 0);
  const otherPeak = fullest(t, (b) => b > 0 && Math.abs(b - fullerPeak) > 1);
  log(`size over the lasso's ${t.selected} voxels: peaks ${centre(t, fullerPeak).toFixed(2)} (${t.counts[fullerPeak]} vx), ${centre(t, otherPeak).toFixed(2)} (${t.counts[otherPeak]} vx)`);
  await dragBox(boxOf(t, fullerPeak));
  await shot('03-tertiary-larger-sphere', '#params');

  n = (await editor()).applied;
  await page.click('#cb-duplicate');
  await waitApplied(n + 1);
  await setGroup(6, 'smaller sphere');
  await waitTertiary('size');
  t = (await editor()).tertiary;
  await dragBox(boxOf(t, otherPeak));
  await shot('04-tertiary-smaller-sphere', '#params');

  // Material 2: the rectangle.
  await tool('rectangle');
  n = (await editor()).applied;
  const a = await client(lo2, yMin), b = await client(hi2, sigmaTh);
  await page.mouse.move(a.x, a.y);
  await page.mouse.down();
  await page.mouse.move(b.x, b.y, { steps: 6 });
  await page.mouse.up();
  await waitApplied(n + 1);
  await setTertiary('size_mid');
  await setGroup(4, 'upper small sphere');
  t = (await editor()).tertiary;
  const ball = fullest(t, (k) => centre(t, k) >= UPPER_RADIUS / 1.5 && centre(t, k) <= UPPER_RADIUS * 1.5);
  log(`size_mid over the rectangle's ${t.selected} voxels: peak ${centre(t, ball).toFixed(2)} (${t.counts[ball]} vx) near radius ${UPPER_RADIUS.toFixed(2)}`);
  await dragBox(boxOf(t, ball));
  await shot('05-tertiary-upper-sphere', '#params');
  await shot('06-combined-editor', '#params');

  // ---- 3. the result: the TF as the server holds it, Dice per sphere
  const { features } = await api(`/api/datasets/${d.id}/features`);
  const feature = features.find((f) => f.id === 'combined');
  check(feature?.kind === 'combined' && feature.tf.entries.length === 3, 'feature "combined" holds a 3-entry CombinedTF');
  fs.writeFileSync(path.join(out, 'combined-tf.json'), JSON.stringify(feature.tf, null, 2));
  for (const id of [4, 5, 6]) {
    const r = await api(`/api/datasets/${d.id}/dice?label=${id}&truth=${id}`);
    check(r.dice >= 0.8, `sphere ${id}: Dice ${r.dice.toFixed(4)} ≥ 0.80 (tp ${r.tp}, fp ${r.fp}, fn ${r.fn})`);
  }

  // Undo and redo of the last edit (the upper sphere's box) change the feature on the
  // server; the editor must read it back, not keep the TF it drew.
  const canonical = (v) => JSON.stringify(v, (k, x) => (x && typeof x === 'object' && !Array.isArray(x)
    ? Object.fromEntries(Object.keys(x).sort().map((key) => [key, x[key]])) : x));
  // The click only sends the request: wait for the server's TF to leave `before` first, or a
  // loaded machine compares the editor with the TF from before the undo.
  const editorMatchesServer = async (what, before) => {
    const serverTf = async () => (await api(`/api/datasets/${d.id}/features`)).features.find((f) => f.id === 'combined').tf;
    let server = await serverTf();
    for (const until = Date.now() + 10000; canonical(server) === canonical(before) && Date.now() < until;) {
      await page.waitForTimeout(50);
      server = await serverTf();
    }
    await page.waitForFunction((want) => {
      const canon = (v) => JSON.stringify(v, (k, x) => (x && typeof x === 'object' && !Array.isArray(x)
        ? Object.fromEntries(Object.keys(x).sort().map((key) => [key, x[key]])) : x));
      return window.combined.state.tf && canon(window.combined.state.tf) === want;
    }, canonical(server), { timeout: 10000 }).catch(() => {});
    const mine = await page.evaluate(() => window.combined.state.tf);
    check(canonical(mine) === canonical(server), `after ${what} the editor holds the server's combined TF`);
    return server;
  };
  await page.click('#undo');
  const undone = await editorMatchesServer('undo', feature.tf);
  check(canonical(undone) !== canonical(feature.tf), 'undo changed the combined TF on the server');
  await page.click('#redo');
  const redone = await editorMatchesServer('redo', undone);
  check(canonical(redone) === canonical(feature.tf), 'redo restored the combined TF');

  // The slices through the spheres (coronal, the middle) with the groups' overlays.
  await page.evaluate((i) => { window.studio.setAxis('y'); window.studio.setIndex(i); }, Math.floor(N / 2));
  await page.waitForFunction((i) => window.studio.state.axis === 'y' && window.studio.state.index === i &&
    window.studio.state.panels.every((p) => p.image), Math.floor(N / 2));
  await page.waitForTimeout(500);
  await shot('07-slices-with-groups');
  await shot('08-3d-view', '#view3d');
  check(pageErrors.length === 0, `no page errors${pageErrors.length ? ': ' + pageErrors.join('; ') : ''}`);
  log(`total ${((Date.now() - t0) / 1000).toFixed(1)} s`);
} catch (e) {
  failed = true;
  console.error(e);
  try { await page.screenshot({ path: path.join(out, 'failure.png') }); } catch { /* no page */ }
} finally {
  await close();
  server.kill('SIGTERM');
}
process.exit(failed ? 1 : 0);
