// End-to-end test of the studio's medical display conventions (issue 25, orientation): two
// NIfTI phantoms of one head stored two ways (RAS identity, and x, y reversed as a DICOM
// series converts), each with a bright block in the patient's left-anterior-superior corner.
// Radiologists expect that corner at the screen's top right on axial and coronal slices
// (anterior / superior up, the patient's left on the right) and at the top left on a
// sagittal slice (seen from the patient's left), with the letters at the panel's edges;
// the neurological convention mirrors axial and coronal. Pixel checks on the panels'
// canvases, screenshots into --out.
//
//   node e2e/orientation.e2e.mjs --mvtf build/bin/mvtf --web build/web/dist --out DIR
import { execFileSync } from 'node:child_process';
import path from 'node:path';
import { arg, browser, check, log, outFolder, serve, shooter, waitStatus } from './harness.mjs';

const mvtf = arg('mvtf', 'build/bin/mvtf');
const web = arg('web', 'dist');
const out = outFolder();

// 40 x 48 x 36 voxels of 60, the block 255 over 60 % of each axis on the L, A, S side.
const phantom = `
import sys, numpy as np, nibabel as nib
out, flipped = sys.argv[1], sys.argv[2] == "1"
v = np.full((40, 48, 36), 60, np.uint8)
L = slice(16, 40) if flipped else slice(0, 24)    # RAS: index x runs to the right
A = slice(0, 29) if flipped else slice(19, 48)    # RAS: index y runs to anterior
v[L, A, 14:36] = 255
v[0, 0, 0] = 0  # the range starts at 0, so the head shows grey
aff = np.diag([-2.0 if flipped else 2.0, -2.0 if flipped else 2.0, 3.0, 1.0])
img = nib.Nifti1Image(v, aff)
img.set_sform(aff, 1); img.set_qform(aff, 1)
nib.save(img, out)
`;
for (const [name, flipped] of [['ras', '0'], ['lps', '1']])
  execFileSync('/usr/bin/python3', ['-c', phantom, path.join(out, 'data', `${name}.nii.gz`), flipped]);
log('phantoms written');

const { server, url, api } = await serve(mvtf, [path.join(out, 'data', 'ras.nii.gz'), path.join(out, 'data', 'lps.nii.gz'),
  '--root', path.join(out, 'data'), '--web', web]);
const { page, close } = await browser({ width: 1200, height: 800 });
let failed = false;
try {
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  const shot = shooter(page, out);
  await page.goto(url);
  await waitStatus(page, /click anchors/, 'studio start');
  const { datasets } = await api('/api/datasets');
  check(datasets.length === 2 && datasets.every((d) => d.frame === 'RAS'), 'both phantoms read in the RAS frame');
  const ax = datasets[0].orientation.radiological;
  check([ax.z.plane, ax.y.plane, ax.x.plane].join() === 'axial,coronal,sagittal', 'z, y, x slices are axial, coronal, sagittal');

  // Where the block's bright pixels sit on the panel, relative to the canvas centre (the
  // image is centred at zoom 1), and whether the left edge carries a yellow letter.
  const look = () => page.evaluate(() => {
    const c = window.studio.state.panels[0].canvas, g = c.getContext('2d');
    const { data } = g.getImageData(0, 0, c.width, c.height);
    let n = 0, sx = 0, sy = 0, letter = false, x0 = c.width, x1 = 0, y0 = c.height, y1 = 0;
    for (let y = 0; y < c.height; y++)
      for (let x = 0; x < c.width; x++) {
        const i = 4 * (y * c.width + x), [r, gg, b] = [data[i], data[i + 1], data[i + 2]];
        if (r > 200 && gg > 200 && b > 200) n++, sx += x, sy += y;
        if (x < c.width / 2 && Math.abs(y - c.height / 2) < 10 && r > 200 && gg > 150 && b < 120) letter = true;
        // The image (grey 60 or the block) against the panel's dark background.
        if (r > 40 && Math.abs(r - b) < 20) x0 = Math.min(x0, x), x1 = Math.max(x1, x), y0 = Math.min(y0, y), y1 = Math.max(y1, y);
      }
    return { dx: (sx / n - (x0 + x1) / 2) / (x1 - x0), dy: (sy / n - (y0 + y1) / 2) / (y1 - y0), letter };
  });
  const show = async (id, axis) => {
    await page.evaluate(async ([i, a]) => {
      if (window.studio.state.dataset.id !== i) { document.getElementById('dataset').value = i; document.getElementById('dataset').dispatchEvent(new Event('change')); }
      window.studio.setAxis(a);
    }, [id, axis]);
    await page.waitForFunction((a) => window.studio.state.axis === a && window.studio.state.panels[0].image, axis);
    await page.waitForTimeout(300);
    return look();
  };
  const expectCorner = (where, got, right, up) => {
    check(got.dx > 0.1 === right && got.dx < -0.1 === !right, `${where}: the L-A-S block is on the screen's ${right ? 'right' : 'left'} (dx ${got.dx.toFixed(2)})`);
    check(got.dy < -0.05 === up, `${where}: ... and at the top (dy ${got.dy.toFixed(2)})`);
    check(got.letter, `${where}: a letter left of the centre`);
  };
  let g;
  for (const d of datasets) {
    g = await show(d.id, 'z');
    await shot(`orientation-${d.name}-axial`, '#panels');
    expectCorner(`${d.name} axial`, g, true, true);
    g = await show(d.id, 'y');
    await shot(`orientation-${d.name}-coronal`, '#panels');
    expectCorner(`${d.name} coronal`, g, true, true);
    g = await show(d.id, 'x');
    await shot(`orientation-${d.name}-sagittal`, '#panels');
    expectCorner(`${d.name} sagittal`, g, false, true);
  }
  const o = datasets[0].orientation;
  const edges = (l) => [l.left, l.right, l.top, l.bottom].join('');
  check(edges(o.radiological.z.letters) === 'RLAP', 'axial letters: R left, L right, A top, P bottom');
  check(edges(o.radiological.y.letters) === 'RLSI', 'coronal letters: R L S I');
  check(edges(o.radiological.x.letters) === 'APSI', 'sagittal letters: A P S I');
  check(edges(o.neurological.z.letters) === 'LRAP', 'neurological axial letters: L R A P');

  // Neurological: the patient's left on the screen's left.
  await page.selectOption('#convention', 'neurological');
  const d0 = datasets[0];
  expectCorner(`${d0.name} axial, neurological`, await show(d0.id, 'z'), false, true);
  await shot('orientation-neurological-axial', '#panels');
  await page.selectOption('#convention', 'radiological');
  // Three linked planes: a click in the coronal plane moves the crosshair there, the axial and
  // sagittal planes to its slices, and the multipanel (axial) to the same axial slice.
  await page.evaluate(() => window.studio.setAxis('z'));
  await page.click('#param-tabs button[data-tab="Planes"]');
  await page.waitForFunction(() => document.querySelector('.planes-row canvas[data-axis="y"]').width > 100);
  await page.waitForTimeout(500);
  const before = await page.evaluate(() => window.studio.crosshair());
  const box = await page.locator('.planes-row canvas[data-axis="y"]').boundingBox();
  await page.mouse.click(box.x + box.width * 0.5, box.y + box.height * 0.3);  // towards superior
  await page.waitForFunction((z0) => window.studio.crosshair()[2] !== z0, before[2]);
  const after = await page.evaluate(() => window.studio.crosshair());
  check(after[1] === before[1] && after[2] > before[2], `a click above the centre of the coronal plane moves the crosshair up: ${before} -> ${after}`);
  await page.waitForFunction((z) => window.studio.state.index === z, after[2]);
  check(true, `the multipanel follows to axial slice ${after[2]}`);
  const caps = await page.locator('.planes-row figcaption').allTextContents();
  check(caps.join('|') === `axial z = ${after[2]}|coronal y = ${after[1]}|sagittal x = ${after[0]}`, `the planes name their slices: ${caps.join(', ')}`);
  await page.evaluate(() => window.studio.setIndex(5));
  await page.waitForFunction(() => window.studio.crosshair()[2] === 5);
  check(true, 'the crosshair follows the multipanel\'s slice');
  await shot('orientation-planes');

  // The ruler (M): 10 pixels across an axial slice of 2 mm pixels is 20 mm; 10 rows of a
  // coronal slice, 3 mm apart, 30 mm.
  const measure = async (axis, from, to) => {
    await page.evaluate((a) => window.studio.setAxis(a), axis);
    await page.waitForFunction((a) => window.studio.state.axis === a && window.studio.state.panels[0].image, axis);
    await page.keyboard.press('m');
    const [p, q] = await page.evaluate(([f, t]) => [window.studio.pixelToClient('', f[0], f[1]), window.studio.pixelToClient('', t[0], t[1])], [from, to]);
    await page.mouse.move(p.x, p.y);
    await page.mouse.down();
    await page.mouse.move(q.x, q.y, { steps: 4 });
    await page.mouse.up();
    return page.textContent('#status');
  };
  // Within a sixth of a pixel: the mouse lands on CSS pixels, not on pixel centres.
  const mm = (text) => Number(/^ruler: ([0-9.]+) mm$/.exec(text)?.[1]);
  const axial = await measure('z', [5, 10], [15, 10]), coronal = await measure('y', [5, 10], [5, 20]);
  check(Math.abs(mm(axial) - 20) <= 0.34, `the ruler reads 20 mm across 10 axial pixels of 2 mm (${axial})`);
  check(Math.abs(mm(coronal) - 30) <= 0.5, `and 30 mm down 10 coronal rows of 3 mm (${coronal})`);
  await shot('orientation-ruler');
  await page.keyboard.press('w');

  // Auto window: the 1st to 99th percentile of the volume (60 and 255 here), from the panel's W/L menu.
  await page.selectOption('figure:first-child select.window-preset', 'auto');
  await page.waitForFunction(() => window.studio.state.panels[0].window.lo === 60);
  const w = await page.evaluate(() => window.studio.state.panels[0].window);
  check(w.lo === 60 && w.hi === 255, `auto window 1-99 %: ${w.lo} - ${w.hi}`);
  const r = await fetch(new URL(`/api/datasets/${d0.id}/window?attribute=nope`, url));
  check(r.status === 400, `an unknown attribute's window is a 400 (${r.status})`);
  check(pageErrors.length === 0, `no page errors (${pageErrors.join('; ')})`);
} catch (e) {
  failed = true;
  console.error(e);
} finally {
  await close();
  server.kill();
}
process.exit(failed ? 1 : 0);
