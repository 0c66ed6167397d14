// End-to-end test of mvtf studio (issue 8): synth tumor -> `mvtf serve` -> Debian's
// chromium driven by playwright-core. Steps: scroll to the slice with the most tumour core;
// click live-wire anchors along the core's boundary (click points from the evaluation
// harness's documented placement on ground truth, guideme/evaluate.hpp, served as
// /truth-anchors); close the lasso; Extract; Dice >= 0.80 against labels 8+9 via the API;
// the 3D view changed; refine with an image-space lasso; export; save the session, delete
// the group, reload the page, load the session and find the same group; extract again with
// 3D tuning; open a MetaImage from the toolbar (and be refused outside the root; the keys then
// reach the studio, ? lists them) and import
// the exported label map into it. A
// screenshot of every step goes to --out.
//
//   node e2e/studio.e2e.mjs --mvtf build/bin/mvtf --web build/web/dist --out DIR
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { arg, browser, check, log, outFolder, serve, shooter, waitStatus as waitFor } from './harness.mjs';

const mvtf = arg('mvtf', 'build/bin/mvtf');
const web = arg('web', 'dist');
const out = outFolder();

execFileSync(mvtf, ['synth', 'tumor', '--seed', '7', '--out', path.join(out, 'data', 'tumor'), '--quiet']);
// A second file for the Open box: the T1c channel as MetaImage, under the root.
execFileSync(mvtf, ['convert', path.join(out, 'data', 'tumor', 'manifest.json'), path.join(out, 'data', 't1c.mha'),
  '--attribute', 'T1c']);
log('synth tumor written');

const { server, url, api } = await serve(mvtf, [path.join(out, 'data', 'tumor', 'manifest.json'), '--root',
  path.join(out, 'data'), '--web', web]);
log(`studio at ${url}`);

const { context, page, close } = await browser();
let failed = false;
try {
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  const shot = shooter(page, out);
  const waitStatus = (re, what) => waitFor(page, re, what);
  const statusText = () => page.textContent('#status');
  const view3d = async () => page.locator('#view3d').screenshot();

  await page.goto(url);
  await waitStatus(/click anchors/, 'studio start');
  await page.waitForFunction(() => window.studio.state.frames > 0 && window.studio.state.panels.every((p) => p.image));
  const { datasets } = await api('/api/datasets');
  const d = datasets[0];
  check(d.attributes.map((a) => a.name).join(',') === 'FLAIR,T1,T1c,T2', `dataset ${d.id} has FLAIR,T1,T1c,T2`);

  // Where a user would click: the evaluation harness's placement on the core's contour.
  const truth = await api(`/api/datasets/${d.id}/truth-anchors?axis=z&ids=8,9&boundary=T1c&count=12`);
  log(`core is largest on z = ${truth.index}; ${truth.anchors.length} anchors`);

  // Scroll to that slice with the wheel over a panel (as in Slicer and ITK-SNAP).
  const panel = page.locator('canvas[data-attribute="T1c"]');
  await panel.hover();
  for (let guard = 0; guard < 400; guard++) {
    const index = await page.evaluate(() => window.studio.state.index);
    if (index === truth.index) break;
    await page.mouse.wheel(0, index < truth.index ? -100 : 100);
  }
  await page.waitForFunction((i) => window.studio.state.index === i && document.getElementById('slice-number').textContent === String(i), truth.index);
  await page.waitForTimeout(300);
  check(await page.evaluate(() => window.studio.state.boundary.join(',')) === 'T1c', 'T1c guides the lasso');
  await shot('01-slice');

  // Zoom every panel in (Ctrl+wheel) about the tumour; the clicks below go through the
  // zoomed view.
  const ax = truth.anchors.reduce((a, p) => a + p[0], 0) / truth.anchors.length;
  const ay = truth.anchors.reduce((a, p) => a + p[1], 0) / truth.anchors.length;
  const centre = await page.evaluate(([x, y]) => window.studio.pixelToClient('T1c', x, y), [Math.round(ax), Math.round(ay)]);
  await page.mouse.move(centre.x, centre.y);
  await page.keyboard.down('Control');
  for (let i = 0; i < 4; i++) await page.mouse.wheel(0, -100);
  await page.keyboard.up('Control');
  await page.waitForFunction(() => window.studio.state.view.zoom > 2);
  check(true, `zoomed to ${(await page.evaluate(() => window.studio.state.view.zoom)).toFixed(2)}x`);

  // A lasso follows the edges of the panel it is drawn on: a click on FLAIR picks FLAIR;
  // Esc clears it, and the anchors below on T1c pick T1c again.
  const flair = await page.evaluate(([x, y]) => window.studio.pixelToClient('FLAIR', x, y), truth.anchors[0]);
  await page.mouse.click(flair.x, flair.y);
  await page.waitForFunction(() => window.studio.state.lasso.anchors.length === 1);
  check(await page.evaluate(() => window.studio.state.boundary.join(',')) === 'FLAIR', 'drawing on FLAIR follows FLAIR');
  await waitStatus(/along the edges of FLAIR/, 'the status line names the boundary it follows');
  await page.keyboard.press('Escape');

  // Live-wire anchors along the boundary, then close on the first anchor.
  const clientOf = (p) => page.evaluate(([x, y]) => window.studio.pixelToClient('T1c', x, y), p);
  for (let i = 0; i < truth.anchors.length; i++) {
    const c = await clientOf(truth.anchors[i]);
    await page.mouse.move(c.x - 4, c.y - 4);
    await page.mouse.move(c.x, c.y, { steps: 3 });
    await page.mouse.click(c.x, c.y);
    await page.waitForFunction((n) => window.studio.state.lasso.anchors.length === n && window.studio.state.wire, i + 1);
    if (i === 5) {
      // The path follows the cursor: move half-way to the next anchor and wait for it.
      const next = await clientOf(truth.anchors[i + 1]);
      await page.mouse.move((c.x + next.x) / 2, (c.y + next.y) / 2, { steps: 4 });
      await page.waitForFunction(() => window.studio.state.livePath.length > 1);
      await shot('02-livewire-following');
    }
  }
  const first = await clientOf(truth.anchors[0]);
  await page.mouse.move(first.x, first.y, { steps: 3 });
  await page.mouse.click(first.x, first.y);
  await page.waitForFunction(() => window.studio.state.lasso.closed);
  check(true, 'lasso closed on the first anchor');
  check(await page.evaluate(() => window.studio.state.boundary.join(',')) === 'T1c', 'drawn on T1c, the lasso follows T1c');
  await shot('03-lasso-closed');
  await panel.screenshot({ path: path.join(out, '03b-lasso-closeup-T1c.png') });

  const before3d = await view3d();
  await page.click('#extract');
  await waitStatus(/^extracted/, 'Extract');
  const steps = (text) => Number(/(\d+) tuning steps/.exec(text)?.[1]);
  const defaultSteps = steps(await statusText());
  log(await statusText());
  await page.waitForFunction(() => window.studio.state.frameVersion === window.studio.state.groups?.version);
  await page.waitForTimeout(200);
  const label = await page.evaluate(() => window.studio.state.selected);
  const dice = await api(`/api/datasets/${d.id}/dice?label=${label}&truth=8,9`);
  check(dice.dice >= 0.8, `Dice of the extracted core against labels 8+9 = ${dice.dice.toFixed(4)} >= 0.80`);
  const sp = d.spacing, extracted = (await api(`/api/datasets/${d.id}/groups`)).groups.find((g) => g.id === label);
  const ml = (extracted.voxels * sp[0] * sp[1] * sp[2] / 1000).toFixed(2);
  await page.waitForFunction((t) => [...document.querySelectorAll('#groups .ml')].some((e) => e.textContent === t), `${ml} ml`);
  check(true, `the group list shows ${ml} ml (${extracted.voxels} voxels × ${sp.join(' × ')} mm)`);
  await page.click('#groups .group-stats');
  await waitStatus(new RegExp(`^group ${label} ".*": ${extracted.voxels} voxels, ${ml} ml; FLAIR .* ± `), 'group statistics');
  log(await statusText());
  // The dataset's own labels, read-only, with their names; drawn over the slices on request;
  // Dice of the selected group against one of them.
  const truthNames = await page.locator('#truth-list li').allTextContents();
  check(truthNames.length === d.truth.length && d.truth.every((t) => truthNames.some((n) => n.includes(`${t.id} ${t.name}`))),
    `the truth labels are listed by name (${truthNames.map((n) => n.replace('Dice', '').trim()).join(', ')})`);
  const panelPng = () => page.locator('#panels figure:nth-child(3) canvas').screenshot();
  const withoutTruth = await panelPng();
  await page.check('#truth-on');
  await page.waitForFunction(() => window.studio.state.truth.image);
  await page.waitForTimeout(100);
  check(Buffer.compare(withoutTruth, await panelPng()) !== 0, 'showing the truth labels changes the slice');
  await shot('04c-truth-shown');
  await page.uncheck('#truth-on');
  await page.click('#truth-list li[data-label="9"] button');
  const dice9 = await api(`/api/datasets/${d.id}/dice?label=${label}&truth=9`);
  await waitStatus(new RegExp(`against .*: Dice ${dice9.dice.toFixed(3)}, Jaccard ${dice9.jaccard.toFixed(3)}`), 'Dice against a truth label');
  const after3d = await view3d();
  fs.writeFileSync(path.join(out, '04a-3d-before.png'), before3d);
  fs.writeFileSync(path.join(out, '04b-3d-after.png'), after3d);
  check(Buffer.compare(before3d, after3d) !== 0, 'the 3D view changed after Extract');
  await shot('04-extracted');
  // The 3D view: the orientation marker names the axes, the context and a clip plane change
  // the frame, and it opens larger (768 x 768) over the slices and back.
  check((await page.evaluate(() => window.studio.state.axes3d)).length === 3, 'the frame says where the axes point (the orientation marker)');
  const frameAt = async (f) => { const n = await page.evaluate(() => window.studio.state.frames); await f();
    await page.waitForFunction((k) => window.studio.state.frames > k, n); await page.waitForTimeout(400); return view3d(); };
  const clipped = await frameAt(() => page.selectOption('#clip3d', 'x<0.5'));
  check(Buffer.compare(clipped, after3d) !== 0, 'a clip plane changes the 3D frame');
  const faint = await frameAt(() => page.locator('#context3d').fill('0.5'));
  check(Buffer.compare(faint, clipped) !== 0, 'the context slider changes the 3D frame');
  await frameAt(() => page.selectOption('#clip3d', ''));
  await frameAt(() => page.locator('#context3d').fill('3'));
  await frameAt(() => page.click('#big3d'));
  check(await page.evaluate(() => document.getElementById('view3d').width) === 768, 'the larger 3D view renders 768 x 768');
  await shot('04d-3d-large');
  await frameAt(() => page.click('#big3d'));
  check(await page.evaluate(() => document.getElementById('view3d').width) === 384, 'and goes back to the side bar');

  // Values under the cursor: the core's centre is in the new group; every channel is named.
  const mid = await clientOf([Math.round(ax), Math.round(ay)]);
  await page.mouse.move(mid.x, mid.y, { steps: 3 });
  await page.waitForFunction((g) => new RegExp(`T1c [-0-9.]+ · T2 [-0-9.]+ · group ${g} · truth (8|9)`).test(document.getElementById('probe').textContent), label);
  check(true, `the probe reads ${await page.textContent('#probe')}`);
  // Window/level: a right-drag on T1c changes its window and its image; R resets it.
  const t1c = () => page.evaluate(() => ({ ...window.studio.state.panels.find((q) => q.attribute === 'T1c').window }));
  const w0 = await t1c();
  const shot0 = await panel.screenshot();
  await page.mouse.down({ button: 'right' });
  await page.mouse.move(mid.x + 80, mid.y + 40, { steps: 6 });
  await page.mouse.up({ button: 'right' });
  await page.waitForFunction((w) => { const q = window.studio.state.panels.find((p) => p.attribute === 'T1c'); return q.window.lo !== w.lo && q.image && q.key.includes(`lo=${q.window.lo}`); }, w0);
  await page.waitForTimeout(200);
  check(Buffer.compare(shot0, await panel.screenshot()) !== 0, 'a right-drag changed the window and the T1c image');
  await page.keyboard.press('r');
  await page.waitForFunction((w) => { const q = window.studio.state.panels.find((p) => p.attribute === 'T1c'); return q.window.lo === w.lo && q.window.hi === w.hi; }, w0);
  check(true, 'R reset the window');

  // A corrective prompt (docs/guideme.md): a freehand exclude lasso over the core's right
  // part on this slice takes voxels out of the group; undo gives them back exactly.
  const groupOf = async () => (await api(`/api/datasets/${d.id}/groups`)).groups.find((g) => g.id === label);
  const voxels0 = (await groupOf()).voxels;
  check((await groupOf()).prompts === true, 'the extracted group takes corrective prompts');
  await page.click('#tools button[data-tool="freehand"]');
  const xs = truth.anchors.map((p) => p[0]), ys = truth.anchors.map((p) => p[1]);
  const bx0 = Math.round(ax), bx1 = Math.max(...xs) + 3, by0 = Math.min(...ys) - 3, by1 = Math.max(...ys) + 3;
  const outline = [[bx0, by0], [bx1, by0], [bx1, by1], [bx0, by1], [bx0, by0 + 2]];
  const b0 = await clientOf(outline[0]);
  await page.mouse.move(b0.x, b0.y);
  await page.mouse.down();
  for (const p of outline.slice(1)) { const c = await clientOf(p); await page.mouse.move(c.x, c.y, { steps: 8 }); }
  await page.mouse.up();
  await page.waitForFunction(() => window.studio.state.lasso.closed);
  await page.click('#prompt-exclude');
  await waitStatus(/^exclude lasso: group/, 'exclude lasso');
  log(await statusText());
  const voxels1 = (await groupOf()).voxels;
  check(voxels1 < voxels0, `the exclude lasso took ${voxels0 - voxels1} voxels out of group ${label}`);
  await page.waitForFunction(() => window.studio.state.frameVersion === window.studio.state.groups?.version);
  await shot('04c-exclude-lasso');
  await page.keyboard.press('Control+z');
  await page.waitForFunction(([id, v]) => window.studio.state.groups?.groups.find((g) => g.id === id)?.voxels === v, [label, voxels0]);
  check((await groupOf()).voxels === voxels0, 'undo gave the excluded voxels back');

  // The inspection lens (T1c over the context) dragged onto the tumour, and the boundary
  // confidence overlay.
  await page.check('#lens-on');
  await page.click('#tools button[data-tool="lens"]');
  const cx = truth.anchors.reduce((a, p) => a + p[0], 0) / truth.anchors.length;
  const cy = truth.anchors.reduce((a, p) => a + p[1], 0) / truth.anchors.length;
  const from = await page.evaluate(() => { const p = window.studio.state.lens; return window.studio.pixelToClient('FLAIR', Math.floor(p.x), Math.floor(p.y)); });
  const to = await page.evaluate(([x, y]) => window.studio.pixelToClient('FLAIR', x, y), [Math.round(cx), Math.round(cy)]);
  await page.mouse.move(from.x, from.y);
  await page.mouse.down();
  await page.mouse.move(to.x, to.y, { steps: 5 });
  await page.mouse.up();
  await page.check('#conf-on');
  await page.waitForFunction(() => window.studio.state.confImage !== undefined);
  await page.waitForTimeout(300);
  const lens = await page.evaluate(() => window.studio.state.lens);
  check(Math.abs(lens.x - cx) < 2 && Math.abs(lens.y - cy) < 2, 'the lens moved onto the tumour');
  await shot('04c-lens-confidence');
  await page.click('#tools button[data-tool="livewire"]');

  // Orbit the 3D view (progressive frames), then refine: an image-space lasso around the
  // left half of the feature as drawn, mode remove.
  const box = await page.locator('#view3d').boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + 40, box.y + box.height / 2 + 10, { steps: 6 });
  await page.mouse.up();
  await page.waitForTimeout(600);
  await page.waitForFunction(() => document.getElementById('render-info').textContent.indexOf('coarse') < 0);
  const featureExtent = () => page.evaluate(() => {
    const c = document.getElementById('view3d');
    const px = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let x0 = c.width, x1 = -1, y0 = c.height, y1 = -1;
    for (let y = 0; y < c.height; y++) for (let x = 0; x < c.width; x++) {
      if (x < 72 && y > c.height - 72) continue;  // the orientation marker's corner (its z axis is blue)
      const i = 4 * (y * c.width + x);
      if (px[i + 2] - px[i] > 40) { x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y); }
    }
    return { x0, x1, y0, y1, width: c.width, rect: c.getBoundingClientRect().width };
  });
  const extent = await featureExtent();
  check(extent.x1 > extent.x0, `the feature is drawn in its colour in the 3D view (x ${extent.x0}..${extent.x1}, y ${extent.y0}..${extent.y1})`);
  const sc = extent.rect / extent.width;
  const midX = (extent.x0 + extent.x1) / 2;
  const poly = [[extent.x0 - 10, extent.y0 - 10], [midX, extent.y0 - 10], [midX, extent.y1 + 10], [extent.x0 - 10, extent.y1 + 10]];
  const groupsBefore = await api(`/api/datasets/${d.id}/groups`);
  const voxelsBefore = groupsBefore.groups.find((g) => g.id === label).voxels;
  await page.keyboard.down('Shift');
  await page.mouse.move(box.x + poly[0][0] * sc, box.y + poly[0][1] * sc);
  await page.mouse.down();
  for (const [x, y] of poly.slice(1)) await page.mouse.move(box.x + x * sc, box.y + y * sc, { steps: 5 });
  await page.mouse.up();
  await page.keyboard.up('Shift');
  await shot('05-3d-lasso');
  await page.click('#remove');
  await waitStatus(/^remove: \d+ voxels removed/, 'image-space lasso');
  log(await statusText());
  const voxelsAfter = (await api(`/api/datasets/${d.id}/groups`)).groups.find((g) => g.id === label).voxels;
  check(voxelsAfter < voxelsBefore && voxelsAfter > 0, `refine removed part of the feature (${voxelsBefore} -> ${voxelsAfter} voxels)`);
  await page.waitForTimeout(500);
  await shot('06-refined');

  // Undo and redo the refinement from the keyboard.
  const voxelsNow = async () => (await api(`/api/datasets/${d.id}/groups`)).groups.find((g) => g.id === label).voxels;
  await page.mouse.move(5, 5);
  await page.keyboard.press('Control+z');
  await waitStatus(/^undo done/, 'undo');
  check(await voxelsNow() === voxelsBefore, 'Ctrl+Z restores the voxels the lasso removed');
  await page.keyboard.press('Control+Shift+z');
  await waitStatus(/^redo done/, 'redo');
  check(await voxelsNow() === voxelsAfter, 'Ctrl+Shift+Z removes them again');

  // A second tab sees the same groups.
  const tab2 = await context.newPage();
  await tab2.goto(url);
  await tab2.waitForFunction((n) => document.querySelectorAll('#groups li').length === 1 &&
    document.querySelector('#groups .voxels').textContent === `${n} vx`, voxelsAfter);
  check(true, 'a second tab shows the same group');
  await tab2.close();

  // Export.
  await page.fill('#export-path', 'tumour-core.seg.nrrd');
  await page.click('#export');
  await waitStatus(/^exported/, 'export');
  check(fs.statSync(path.join(out, 'data', 'tumour-core.seg.nrrd')).size > 0, 'label map exported under the root');

  // Rename, save the session, delete the group, reload, load the session.
  const name = page.locator(`#groups li[data-label="${label}"] .group-name`);
  await name.fill('tumour core');
  await name.press('Enter');
  await page.waitForFunction(() => (document.querySelector('#groups .group-name')?.value ?? '') === 'tumour core');
  await page.fill('#session-name', 'e2e');
  await page.click('#save');
  await waitStatus(/^session saved/, 'save session');
  await page.click(`#groups li[data-label="${label}"] .group-delete`);
  await page.waitForFunction(() => document.querySelectorAll('#groups li').length === 0);
  // The view lives in the URL: zoom and a window set before the reload come back with the slice.
  await page.evaluate(() => {
    const st = window.studio.state;
    st.view.zoom = 1.5;
    st.panels[1].window = { lo: 0.25, hi: 0.75 };
    window.studio.redraw();
  });
  await page.waitForFunction(() => location.hash.includes('1.5'));
  await page.reload();
  await waitStatus(/click anchors/, 'reload');
  const kept = await page.evaluate(() => ({ index: window.studio.state.index, zoom: window.studio.state.view.zoom, w: window.studio.state.panels[1].window }));
  check(kept.index === truth.index && kept.zoom === 1.5 && kept.w.lo === 0.25 && kept.w.hi === 0.75,
    `the reload keeps the slice, zoom and window (${JSON.stringify(kept)})`);
  check(await page.locator('#groups li').count() === 0, 'after delete and reload the group list is empty');
  await page.selectOption('#sessions', 'e2e');
  await page.click('#load');
  await waitStatus(/^session "e2e" loaded/, 'load session');
  await page.waitForFunction(() => document.querySelectorAll('#groups li').length === 1);
  const groups = (await api(`/api/datasets/${d.id}/groups`)).groups;
  check(groups.length === 1 && groups[0].name === 'tumour core' && groups[0].voxels === voxelsAfter,
    `the session brings back "tumour core" with ${voxelsAfter} voxels`);
  check(await page.evaluate(() => window.studio.state.index) === truth.index, 'the session restores the slice');
  // A full frame of the loaded groups (one of the reload's own frames may land after the
  // click, and shows none).
  await page.waitForFunction(() => window.studio.state.frameVersion === window.studio.state.groups?.version);
  const loaded3d = await featureExtent();
  check(loaded3d.x1 > loaded3d.x0, 'the loaded group is drawn in the 3D view');
  await shot('07-session-loaded');

  // The same lasso again, extracted with the tuning options beyond the reference (the
  // "3D tuning" box): a second group, as good against the truth.
  await page.click('#tools button[data-tool="livewire"]');
  for (let i = 0; i < truth.anchors.length; i++) {
    const c = await clientOf(truth.anchors[i]);
    await page.mouse.move(c.x, c.y, { steps: 2 });
    await page.mouse.click(c.x, c.y);
    await page.waitForFunction((n) => window.studio.state.lasso.anchors.length === n && window.studio.state.wire, i + 1);
  }
  const again = await clientOf(truth.anchors[0]);
  await page.mouse.move(again.x, again.y, { steps: 2 });
  await page.mouse.click(again.x, again.y);
  await page.waitForFunction(() => window.studio.state.lasso.closed);
  await page.check('#tune-3d');
  // The loaded group holds these voxels: by default a new feature leaves other groups'
  // voxels to them (and would be nearly empty here); "give up all" lets it take them.
  await page.selectOption('#overwrite', 'all');
  await page.click('#extract');
  await waitStatus(/^extracted/, 'Extract with 3D tuning');
  log(await statusText());
  check(!/stay with other groups/.test(await statusText()), 'with "give up all" the new group takes the old one\'s voxels');
  const deepLabel = await page.evaluate(() => window.studio.state.selected);
  const deepDice = await api(`/api/datasets/${d.id}/dice?label=${deepLabel}&truth=8,9`);
  check(deepLabel !== groups[0].id && deepDice.dice >= 0.8,
    `3D tuning: a new group (label ${deepLabel}), Dice against labels 8+9 = ${deepDice.dice.toFixed(4)} >= 0.80`);
  // The box reached the server: the reference's tuning with a full scan takes many more steps
  // than the default's interval search (ignored, both would be the default's).
  const deepSteps = steps(await statusText());
  check(deepSteps > 2 * defaultSteps, `3D tuning ran the reference's full scan: ${deepSteps} tuning steps against the default's ${defaultSteps}`);
  await shot('08-extracted-3d-tuning');

  // Open another file from the toolbar: refused outside the root, then a MetaImage under it.
  await page.fill('#open-path', '/etc/hostname');
  await page.click('#open');
  await waitStatus(/^Open failed: .*outside the server's roots/, 'open outside the root refused');
  check(await page.isVisible('#error') && /^Open failed: .*outside the server's roots/.test(await page.textContent('#error-text')),
    'the refusal stays in the error banner');
  await page.click('#error-close');
  check(!(await page.isVisible('#error')), 'the error banner is dismissed');
  await page.fill('#open-path', 't1c.mha');
  await page.press('#open-path', 'Enter');
  await waitStatus(/^opened t1c\.mha as t1c/, 'open a MetaImage');
  check(await page.locator('#dataset option').count() === 2, 'the dataset list holds the opened file');
  await page.waitForFunction(() => window.studio.state.dataset.id === 't1c' &&
    document.querySelectorAll('canvas[data-attribute]').length === 1 && window.studio.state.panels.every((p) => p.image));
  // Keyboard after Open + Enter: the focus has left the path box, so keys reach the studio.
  check(await page.evaluate(() => document.activeElement?.id !== 'open-path'), 'after Open the focus left the path box');
  await page.keyboard.press('y');
  await page.waitForFunction(() => window.studio.state.axis === 'y');
  check(await page.inputValue('#open-path') === 't1c.mha', 'Y switched the axis and typed nothing into the path box');
  await page.keyboard.press('b');
  check(await page.evaluate(() => window.studio.state.tool) === 'seed', 'B picks the seed brush');
  await page.keyboard.press('w');
  await page.keyboard.press('z');
  await page.waitForFunction(() => window.studio.state.axis === 'z');
  await page.keyboard.press('?');
  check(await page.isVisible('#shortcuts'), '? shows the shortcut list');
  await shot('09a-shortcuts');
  await page.keyboard.press('Escape');
  check(!(await page.isVisible('#shortcuts')), 'Esc closes it');
  for (const tab of ['Projection', 'Combined 2D+1D', 'HDTF / PCP']) {  // one attribute: no tab fails
    await page.click(`text=${tab}`);
    await page.waitForTimeout(400);
    const after = await statusText();
    check(!/failed/.test(after), `the ${tab} tab does not fail on a one-attribute dataset (status: "${after}")`);
  }
  await shot('09-opened-metaimage');

  // The core exported from the first dataset, imported into this one (same grid).
  await page.fill('#export-path', 'tumour-core.seg.nrrd');
  await page.click('#import');
  await waitStatus(/^imported 1 group\(s\)/, 'import the exported label map');
  await page.waitForFunction((n) => document.querySelectorAll('#groups li').length === 1 &&
    document.querySelector('#groups .voxels').textContent === `${n} vx`, voxelsAfter);
  check(true, `the imported group has the exported ${voxelsAfter} voxels`);
  await shot('10-imported-labels');
  check(pageErrors.length === 0, `no page errors${pageErrors.length ? ': ' + pageErrors.join('; ') : ''}`);
} catch (e) {
  failed = true;
  console.error(e);
  try { await context.pages()[0].screenshot({ path: path.join(out, 'failure.png') }); } catch { /* ignore */ }
} finally {
  await close();
  server.kill('SIGTERM');
}
log(failed ? 'FAILED' : 'passed');
process.exit(failed ? 1 : 0);
