// End-to-end test of the sample-based editors (issue 9) on `mvtf synth seismic`, in
// chromium, scored with Dice against the ground truth through the API:
//
//   channel (truth 1): sample lasso on the slice → HDTF tab: lock the context (amplitude,
//     §4.7.2), KDE HDTF from the samples → 3D brush: one click on the channel in the 3D
//     view → Dice of the segment group;
//   salt dome (truth 2): sample lasso → Projection tab: Gaussian TFs (k = 3) → uncheck a
//     component that classifies more than a quarter of the volume (the background under
//     the lasso, seen as the whole volume lighting up) → 2D brush: one click on the salt
//     in the slice → Dice.
//
// The user is replaced by documented placements, as in web/e2e/studio.e2e.mjs:
//   * the lasso: of the three axes, the slice whose truth contour (GET /truth-anchors, the
//     evaluation harness's placement, with snap 0 and 64 points: points evenly spaced on
//     the feature's outer contour) encloses the largest area; the polygon through those
//     points is drawn with the mouse in the Samples tool;
//   * the seed: the selected pixel nearest to the selection's centroid that the TF
//     classifies (read from the label overlay), i.e. one click on the middle of the
//     feature, made in the 3D view seen face-on along the lasso's axis (GET /screen-point
//     gives where that voxel appears), where the 3D brush picks the first drawn voxel
//     (channel), or on the slice with the 2D brush (salt).
// Every view is screenshotted into --out. Also exercised: an axis brush, a pair widget,
// dragging both and deleting one, threshold slider, undo.
//
//   node e2e/hdtf.e2e.mjs --mvtf build/bin/mvtf --web build/web/dist --out DIR
import { execFileSync } from 'node:child_process';
import path from 'node:path';
import { arg, browser, check, log, outFolder, serve, shooter, waitStatus } from './harness.mjs';

const mvtf = arg('mvtf', 'build/bin/mvtf');
const web = arg('web', 'dist');
const out = outFolder();
const DICE = 0.8;

execFileSync(mvtf, ['synth', 'seismic', '--out', path.join(out, 'data', 'seismic'), '--quiet']);
log('synth seismic written');
const { server, url, api } = await serve(mvtf, [path.join(out, 'data', 'seismic', 'manifest.json'), '--root', path.join(out, 'data'), '--web', web]);
log(`studio at ${url}`);
const { page, close } = await browser();
const shot = shooter(page, out);
const results = {};
let failed = false;
const pageErrors = [];
page.on('pageerror', (e) => pageErrors.push(String(e)));
try {
  await page.goto(url);
  await waitStatus(page, /click anchors/, 'studio start');
  await page.waitForFunction(() => window.studio.state.frames > 0 && window.studio.state.panels.every((p) => p.image));
  const d = (await api('/api/datasets')).datasets[0];
  const base = `/api/datasets/${d.id}`;
  check(d.context === 'amplitude' && d.attributes.length === 5, `seismic: ${d.attributes.map((a) => a.name).join(', ')}`);
  // Survey conventions: axes by their names, slices by line number and time, no patient letters.
  const axesText = await page.locator('#axes button').allTextContents();
  check(axesText.join() === 'Inline,Crossline,Time', `the axis buttons read ${axesText.join(', ')}`);
  check(await page.textContent('#plane') === `time ${4 * (await page.evaluate(() => window.studio.state.index))} ms`,
    `the time slice is named by its time: ${await page.textContent('#plane')}`);
  await page.evaluate(() => window.studio.setAxis('x'));
  await page.waitForFunction(() => document.getElementById('plane').textContent === `inline ${window.studio.state.index}`);
  check(await page.isVisible('#exaggerate2d') && !(await page.isVisible('#convention')), 'a survey gets a vertical exaggeration, not the radiological switch');
  await page.evaluate(() => window.studio.setAxis('z'));
  await shot('01-start');

  const groups = () => api(`${base}/groups`);
  const feature = async () => (await api(`${base}/features`)).features[0].tf;
  // Polls `cond` on the feature's TF (through the API, uncached) until it holds.
  async function until(cond, what, timeout = 30000) {
    for (const end = Date.now() + timeout; Date.now() < end; await new Promise((r) => setTimeout(r, 100)))
      if (cond(await feature())) return;
    throw new Error(`timed out waiting for ${what}`);
  }
  const versionAfter = async (v) => page.waitForFunction((x) => (window.studio.state.groups?.version ?? 0) > x, v, { timeout: 60000 });

  // The lasso placement (see the top of this file), drawn with the Samples tool.
  async function lasso(id) {
    let best = null;
    for (const axis of ['x', 'y', 'z']) {
      const t = await api(`${base}/truth-anchors?axis=${axis}&ids=${id}&boundary=amplitude&count=64&snap=0`).catch(() => null);
      if (!t) continue;
      const p = t.anchors;
      const area = Math.abs(p.reduce((s, [x, y], i) => { const [u, v] = p[(i + 1) % p.length]; return s + x * v - u * y; }, 0)) / 2;
      if (!best || area > best.area) best = { ...t, area };
    }
    log(`truth ${id}: lasso on ${best.axis} = ${best.index}, ${best.anchors.length} points, area ${best.area.toFixed(0)} px`);
    await page.click(`#axes button[data-axis="${best.axis}"]`);
    await page.locator('#slice').fill(String(best.index));
    await page.waitForFunction((i) => window.studio.state.index === i, best.index);
    await page.click('#tools button[data-tool="samples"]');
    await page.selectOption('#sample-mode', 'new');
    const client = await page.evaluate((pts) => pts.map(([x, y]) => window.studio.pixelToClient('amplitude', x, y)), best.anchors);
    await page.mouse.move(client[0].x, client[0].y);
    await page.mouse.down();
    for (const c of [...client.slice(1), client[0]]) await page.mouse.move(c.x, c.y, { steps: 2 });
    await page.mouse.up();
    await page.waitForFunction(() => /\d+ samples on/.test(document.getElementById('sample-count').textContent));
    const s = await api(`${base}/samples?bins=64`);
    check(s.count > 50 && s.pcp.layers[0].pair.length > 0, `${s.count} samples selected, their PCP layer has ${s.pcp.layers[0].pair.length} quads`);
    return best;
  }

  // The seed: the selected pixel nearest the selection's centroid that `group` classifies.
  async function seedPixel(l, groupColor) {
    return page.evaluate(async ({ base, axis, index, color }) => {
      const read = async (p) => {
        const b = await createImageBitmap(await (await fetch(p)).blob());
        const c = new OffscreenCanvas(b.width, b.height);
        const ctx = c.getContext('2d');
        ctx.drawImage(b, 0, 0);
        return ctx.getImageData(0, 0, b.width, b.height);
      };
      const sel = await read(`${base}/samples/slice?axis=${axis}&index=${index}`);
      const lab = await read(`${base}/labels/slice?axis=${axis}&index=${index}&t=${Date.now()}`);
      const rgb = [1, 3, 5].map((i) => parseInt(color.slice(i, i + 2), 16));
      let cx = 0, cy = 0, n = 0;
      for (let i = 0; i < sel.width * sel.height; i++) if (sel.data[4 * i + 3]) { cx += i % sel.width; cy += Math.floor(i / sel.width); n++; }
      cx /= n; cy /= n;
      let best = null, dist = Infinity;
      for (let i = 0; i < sel.width * sel.height; i++) {
        if (!sel.data[4 * i + 3] || !lab.data[4 * i + 3]) continue;
        if (rgb.some((v, k) => Math.abs(lab.data[4 * i + k] - v) > 2)) continue;
        const x = i % sel.width, y = Math.floor(i / sel.width), dd = (x - cx) ** 2 + (y - cy) ** 2;
        if (dd < dist) { dist = dd; best = { x, y }; }
      }
      return best;
    }, { base, axis: l.axis, index: l.index, color: groupColor });
  }

  // Slice pixel -> voxel (core/slice.hpp): x-slices are (y, z), y-slices (x, z), z-slices (x, y).
  const voxelOf = (l, p) => (l.axis === 'x' ? [l.index, p.x, p.y] : l.axis === 'y' ? [p.x, l.index, p.y] : [p.x, p.y, l.index]);

  // Orbit the 3D view with the mouse until it looks along the lasso's axis.
  async function faceOn(axis) {
    const target = { x: { azimuth: 0, elevation: 0 }, y: { azimuth: 90, elevation: 0 }, z: { azimuth: 0, elevation: -89 } }[axis];
    const box = await page.locator('#view3d').boundingBox();
    const scale = box.width / 384;
    const cx = box.x + box.width / 2, cy = box.y + box.height / 2;
    // Drags of at most 150 px (0.5° per pixel) that stay on the canvas.
    for (let guard = 0; guard < 10; guard++) {
      const v = await page.evaluate(() => window.studio.state.view3d);
      const dx = Math.max(-150, Math.min(150, -(target.azimuth - v.azimuth) / 0.5));
      const dy = Math.max(-150, Math.min(150, (target.elevation - v.elevation) / 0.5));
      if (Math.abs(dx) < 1 && Math.abs(dy) < 1) break;
      await page.mouse.move(cx - dx / 2 * scale, cy - dy / 2 * scale);
      await page.mouse.down();
      await page.mouse.move(cx + dx / 2 * scale, cy + dy / 2 * scale, { steps: 6 });
      await page.mouse.up();
    }
    return page.evaluate(() => window.studio.state.view3d);
  }

  async function seedIn3d(l, from) {
    const groupColor = (await groups()).groups.find((g) => g.id === from).color;
    const px = await seedPixel(l, groupColor);
    check(px !== null, `a classified pixel inside the lasso: ${JSON.stringify(px)}`);
    const voxel = voxelOf(l, px);
    const view = await faceOn(l.axis);
    // The frame's layout too: the survey is drawn in voxels, time down.
    const sp = await api(`${base}/screen-point?voxel=${voxel.join(',')}&azimuth=${view.azimuth}&elevation=${view.elevation}&zoom=${view.zoom}&width=384&height=384&geometry=${view.geometry}&exaggerate_z=${view.exaggerate_z}&z_down=${view.z_down}`);
    check(sp.visible, `seed voxel ${voxel} appears at (${sp.x.toFixed(1)}, ${sp.y.toFixed(1)}) in the 3D view`);
    await page.click('#refine-pick');
    await page.selectOption('#refine-mode', 'new');
    const box = await page.locator('#view3d').boundingBox();
    const v0 = (await groups()).version;
    const frames = await page.evaluate(() => window.studio.state.frames);
    await page.mouse.click(box.x + (sp.x * box.width) / 384, box.y + (sp.y * box.height) / 384);
    await versionAfter(v0);
    await page.waitForFunction((n) => window.studio.state.frames >= n + 2, frames, { timeout: 20000 }).catch(() => log('no new 3D frame yet'));
    await page.click('#refine-pick');  // off again
    const g = (await groups()).groups.filter((x) => x.feature === null).at(-1);
    return g;
  }

  // The 2D brush (§4.4.3): one click with the Seed brush on that pixel of the slice.
  async function seedIn2d(l, from) {
    const groupColor = (await groups()).groups.find((g) => g.id === from).color;
    const px = await seedPixel(l, groupColor);
    check(px !== null, `a classified pixel inside the lasso: ${JSON.stringify(px)}`);
    await page.click('#tools button[data-tool="seed"]');
    await page.selectOption('#refine-mode', 'new');
    const c = await page.evaluate(({ x, y }) => window.studio.pixelToClient('amplitude', x, y), px);
    const v0 = (await groups()).version;
    await page.mouse.move(c.x, c.y);
    const frames = await page.evaluate(() => window.studio.state.frames);
    await page.mouse.down();
    await page.mouse.up();
    await versionAfter(v0);
    await page.waitForFunction((n) => window.studio.state.frames >= n + 2, frames, { timeout: 20000 }).catch(() => log('no new 3D frame yet'));
    return (await groups()).groups.filter((x) => x.feature === null).at(-1);
  }

  // ------------------------------------------------------------ channel: lasso → KDE HDTF → 3D seed
  const channel = await lasso(1);
  await shot('02-channel-lasso');
  await page.click('#param-tabs button[data-tab="HDTF / PCP"]');
  await page.waitForFunction(() => document.querySelectorAll('#hdtf-pairs canvas').length === 4);
  await shot('03-hdtf-samples-pcp', '#hdtf-editor');
  await page.click('.hdtf-lock[data-axis="amplitude"]');
  let v = (await groups()).version;
  await page.click('#hdtf-kde');
  await versionAfter(v);
  let f = (await api(`${base}/features`)).features;
  check(f.length === 1 && f[0].kind === 'hdtf' && f[0].tf.axes[0].locked === true, 'feature "samples" is a KDE HDTF with amplitude locked');
  const tfDice = (await api(`${base}/dice?label=10&truth=1`)).dice;
  log(`channel: KDE HDTF group alone, Dice ${tfDice.toFixed(3)}`);
  await page.waitForTimeout(500);
  await shot('04-channel-kde');
  await shot('05-channel-pcp-classified', '#hdtf-editor');

  // The threshold slider re-generates the KDE maps; an axis brush shapes them; undo.
  const rasterSize = (tf) => tf.groups[0].pairs.reduce((s, p) => s + (p.raster?.length ?? 0), 0);
  const before = rasterSize(f[0].tf);
  v = (await groups()).version;
  await page.locator('#hdtf-threshold').fill('0.3');
  await versionAfter(v);
  await until((tf) => rasterSize(tf) !== before, 'the KDE at threshold 0.30');
  const t30 = await feature();
  check(rasterSize(t30) < before, `threshold 0.30 keeps fewer KDE bins (${rasterSize(t30)} < ${before})`);
  const pcpBox = await page.locator('#pcp').boundingBox();
  v = (await groups()).version;
  const ax = pcpBox.x + (40 + (720 - 110) * 0.25) * (pcpBox.width / 720);  // axis 1 (inst_amplitude)
  await page.mouse.move(ax, pcpBox.y + 120 * (pcpBox.height / 290));
  await page.mouse.down();
  await page.mouse.move(ax, pcpBox.y + 170 * (pcpBox.height / 290), { steps: 5 });
  await page.mouse.up();
  await versionAfter(v);
  const brushed = rasterSize(t30);
  await until((tf) => rasterSize(tf) !== brushed, 'the axis brush');
  const w = await page.evaluate(() => window.mvtfHdtf.axisWidgets);
  log(`axis widget ${w[0].shape} on ${w[0].axis}: [${w[0].lo.toFixed(3)}, ${w[0].hi.toFixed(3)}]`);
  const shaped = (await api(`${base}/features`)).features[0].tf;
  check(rasterSize(shaped) < rasterSize(t30), `an axis brush on inst_amplitude drops KDE bins outside it (${rasterSize(shaped)} < ${rasterSize(t30)})`);
  await shot('06-axis-brush', '#hdtf-editor');
  await page.locator('#pair-2').scrollIntoViewIfNeeded();
  const pair = await page.locator('#pair-2').boundingBox();
  v = (await groups()).version;
  await page.mouse.move(pair.x + 15, pair.y + 15);
  await page.mouse.down();
  await page.mouse.move(pair.x + 50, pair.y + 50, { steps: 4 });
  await page.mouse.up();
  await until((tf) => tf.groups[0].pairs[2].widgets?.length === 1, 'the pair widget');
  check(true, 'a rectangle drawn on pair 3 is a widget of its pair map');
  await shot('07-pair-widget', '#hdtf-editor');

  // Widgets stay editable (widget-edit.ts). The axis brush (canvas y 120..170) left no KDE
  // bins in the two pairs on inst_amplitude (the channel's values lie above it): drag it
  // 30 px up by its inside (both edges shift), then its top edge up to y = 30, so that it
  // covers the channel again; drag the pair rectangle by (20, 10) px (moved whole, same
  // size) — the three drags go out as one or two coalesced feature PUTs — then select
  // the rectangle and press Delete.
  const span = (a) => a.max - a.min;
  const ia = d.attributes[1], perPx = span(ia) / (290 - 14 - 18);
  const aw0 = (await page.evaluate(() => window.mvtfHdtf.axisWidgets))[0];
  const mapsOf = (tf) => JSON.stringify(tf.groups[0].pairs.slice(0, 2));  // the pairs on inst_amplitude
  const tf0 = await feature(), beforeMove = mapsOf(tf0), r0 = tf0.groups[0].pairs[2].widgets[0];
  const pb = await page.locator('#pcp').boundingBox();  // the pair step may have scrolled
  const sy = pb.height / 290, gx = pb.x + (40 + (720 - 110) * 0.25 - 15) * (pb.width / 720);
  for (const [y0, y1] of [[145, 115], [90, 30]]) {
    await page.mouse.move(gx, pb.y + y0 * sy);
    await page.mouse.down();
    await page.mouse.move(gx, pb.y + y1 * sy, { steps: 2 });
    await page.mouse.up();
  }
  await page.mouse.move(pair.x + 32, pair.y + 32);
  await page.mouse.down();
  await page.mouse.move(pair.x + 52, pair.y + 42, { steps: 2 });
  await page.mouse.up();
  const settled = () => page.waitForFunction(() => window.mvtfHdtf.pending === 0 && !window.mvtfHdtf.edit);
  await settled();
  check(mapsOf(await feature()) !== beforeMove, 'the edited axis brush changed the TF');
  const aw1 = (await page.evaluate(() => window.mvtfHdtf.axisWidgets))[0];
  const want = [aw0.lo + 30 * perPx, ia.min + (290 - 18 - 30) * perPx];
  // Within a pixel: the page's mouse events land on whole CSS pixels.
  check(Math.abs(aw1.lo - want[0]) < perPx && Math.abs(aw1.hi - want[1]) < perPx,
    `axis brush moved 30 px up, then its top edge to y = 30: [${aw0.lo.toFixed(3)}, ${aw0.hi.toFixed(3)}] -> [${aw1.lo.toFixed(3)}, ${aw1.hi.toFixed(3)}] (want [${want.map((x) => x.toFixed(3))}])`);
  const edited = await feature();
  check(rasterSize({ groups: [{ pairs: edited.groups[0].pairs.slice(0, 2) }] }) > 0, `the TF's pairs on inst_amplitude have KDE bins again (${rasterSize({ groups: [{ pairs: edited.groups[0].pairs.slice(0, 2) }] })})`);
  const r1 = edited.groups[0].pairs[2].widgets[0];  // the server stores float32
  const [sx2, sy2] = [span(d.attributes[2]), span(d.attributes[3])];
  const [dx, dy] = [(20 / pair.width) * sx2, (-10 / pair.height) * sy2];
  check(Math.abs(r1.min[0] - (r0.min[0] + dx)) < sx2 / pair.width && Math.abs(r1.min[1] - (r0.min[1] + dy)) < sy2 / pair.height &&
    Math.abs((r1.max[0] - r1.min[0]) - (r0.max[0] - r0.min[0])) < 1e-5 * sx2 && Math.abs((r1.max[1] - r1.min[1]) - (r0.max[1] - r0.min[1])) < 1e-5 * sy2,
    `pair rectangle dragged: min (${r0.min.map((x) => x.toFixed(3))}) -> (${r1.min.map((x) => x.toFixed(3))}), same size`);
  await shot('07b-widgets-edited', '#hdtf-editor');
  await page.mouse.click(pair.x + 52, pair.y + 42);
  await page.keyboard.press('Delete');
  await settled();
  check(!(await feature()).groups[0].pairs[2].widgets?.length, 'the deleted pair widget left the TF');
  check((await page.evaluate(() => window.mvtfHdtf.selected)) === null, 'Delete removed the selected pair widget from the TF');
  // Back to the KDE at the default threshold, without widgets.
  await page.click('#hdtf-clear');
  v = (await groups()).version;
  await page.locator('#hdtf-threshold').fill('0.15');
  await versionAfter(v);
  await until((tf) => tf.groups[0].pairs.every((p) => !p.widgets?.length) && rasterSize(tf) === before, 'the KDE at 0.15 without widgets');
  const again = (await api(`${base}/dice?label=10&truth=1`)).dice;
  check(Math.abs(again - tfDice) < 1e-9, `threshold back at 0.15 without widgets: the same classification (Dice ${again.toFixed(4)})`);

  const seg = await seedIn3d(channel, 10);
  const channelDice = (await api(`${base}/dice?label=${seg.id}&truth=1`)).dice;
  results.channel = { tf: tfDice, segment: channelDice, voxels: seg.voxels };
  log(`channel: segment group ${seg.id} (${seg.voxels} voxels) Dice ${channelDice.toFixed(3)}`);
  await page.waitForTimeout(800);
  await shot('08-channel-seeded');
  await shot('09-channel-3d', '#view3d');
  check(channelDice >= DICE, `channel: lasso → KDE HDTF → 3D seed, Dice ${channelDice.toFixed(3)} >= ${DICE}`);

  // ------------------------------------------------------------ salt dome: lasso → Gaussian TFs → 3D seed
  const salt = await lasso(2);
  await shot('10-salt-lasso');
  await page.click('#param-tabs button[data-tab="Projection"]');
  await page.fill('#gmm-k', '3');
  v = (await groups()).version;
  await page.click('#gmm-run');
  await versionAfter(v);
  f = (await api(`${base}/features`)).features;
  check(f.length === 1 && f[0].kind === 'projected' && f[0].groups.length === 3, `feature "samples" switched to the Gaussian TF: groups ${f[0].groups}`);
  const comps = await Promise.all(f[0].groups.map(async (g) => ({ g, dice: (await api(`${base}/dice?label=${g}&truth=2`)).dice })));
  log(`salt: components ${comps.map((c) => `${c.g}: Dice ${c.dice.toFixed(3)}`).join(', ')}`);
  await shot('11-projection', '#projection-view');
  await shot('12-salt-gmm');
  // Picking the salt's components as a user would from what the studio shows, not from the
  // truth: a component that lights up more than a quarter of the volume (the group
  // manager's count, the 3D view filled) is the background under the lasso — uncheck it.
  const total = d.dims[0] * d.dims[1] * d.dims[2];
  const counts = Object.fromEntries((await groups()).groups.map((g) => [g.id, g.voxels]));
  const drop = f[0].groups.filter((g) => counts[g] > total / 4);
  for (const g of drop) {
    v = (await groups()).version;
    await page.click(`.gmm-keep[data-group="${g}"]`);
    await versionAfter(v);
  }
  const kept = (await api(`${base}/features`)).features[0].groups;
  log(`salt: dropped components ${drop.join(', ') || 'none'}; kept ${kept.join(', ')}`);
  check(kept.length >= 1, 'at least one Gaussian component kept');
  await page.waitForTimeout(600);
  await shot('12b-salt-components-kept');
  await shot('12c-projection-kept', '#projection-view');
  // The seed (2D brush on the slice: in the 3D view the flat seismic slab — 25 m traces,
  // 4 ms samples — hides the salt behind the components' other voxels along any
  // face-on ray) grows within the kept components.
  const saltSeg = await seedIn2d(salt, kept[0]);
  const saltDice = (await api(`${base}/dice?label=${saltSeg.id}&truth=2`)).dice;
  results.salt = { components: comps, kept, segment: saltDice, voxels: saltSeg.voxels };
  log(`salt: segment group ${saltSeg.id} (${saltSeg.voxels} voxels) Dice ${saltDice.toFixed(3)}`);
  await page.waitForTimeout(800);
  await shot('13-salt-seeded');
  await shot('14-salt-3d', '#view3d');
  check(saltDice >= DICE, `salt dome: lasso → Gaussian TFs → 2D seed, Dice ${saltDice.toFixed(3)} >= ${DICE}`);

  // The survey (25 m x 25 m x 4 ms) laid out in unit voxels with z doubled and time down:
  // physically it is a slab 6.25 times flatter than its samples.
  const framesBefore = await page.evaluate(() => {
    Object.assign(window.studio.state.view3d, { azimuth: 60, elevation: 15, zoom: 1.4 });
    return window.studio.state.frames;
  });
  // The synthetic survey's manifest says so ("display"): the view starts in voxels, time down.
  check(await page.evaluate(() => window.studio.state.view3d.geometry === 'index' && window.studio.state.view3d.z_down),
    'the survey opens in voxels with time down');
  await page.selectOption('#geometry3d', 'index');
  await page.check('#zdown3d');
  await page.fill('#exaggerate3d', '2');
  await page.locator('#exaggerate3d').dispatchEvent('change');
  await page.waitForFunction((n) => window.studio.state.frames > n, framesBefore, { timeout: 20000 });
  const layout = await page.evaluate(() => window.studio.state.view3d);
  check(layout.geometry === 'index' && layout.exaggerate_z === 2 && layout.z_down, 'the 3D view laid out in voxels, z x 2, time down');
  await page.waitForTimeout(1000);
  await shot('15-survey-in-voxels', '#view3d');

  // Undo takes the salt segment back; the groups list shows TF and segment groups.
  const beforeUndo = (await groups()).groups.length;
  await page.click('#undo');
  await page.waitForFunction((n) => window.studio.state.groups.groups.length === n - 1, beforeUndo);
  check(true, 'undo removed the salt segment group');
  check(pageErrors.length === 0, `no page errors (${pageErrors.join('; ')})`);
  log(`RESULTS ${JSON.stringify(results)}`);
} catch (e) {
  failed = true;
  console.error(e);
  if (pageErrors.length) log(`page errors: ${pageErrors.join('; ')}`);
  log(`RESULTS ${JSON.stringify(results)}`);
  try { await page.screenshot({ path: path.join(out, 'failure.png') }); } catch { /* ignore */ }
} finally {
  await close();
  server.kill('SIGTERM');
}
process.exit(failed ? 1 : 0);
