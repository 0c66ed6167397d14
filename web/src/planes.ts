// Three linked planes (issue 25), as in 3D Slicer's and ITK-SNAP's layouts: the axial,
// coronal and sagittal slices of one channel through a crosshair, in the parameter area
// beside the multipanel of every channel. A click or drag in a plane moves the crosshair
// there and the other two planes to its slices; the wheel scrolls a plane; the multipanel's
// slice follows the crosshair along its axis, and the crosshair follows the multipanel.
import { getBitmap, query } from './api';
import * as studio from './studio';
import { Point, SliceView, axisIndex as at, canvasToPixel, imageMatrix, pixelSize, pixelToCanvas, sliceLabel, sliceShape } from './view';

type Axis = studio.Axis;
interface Plane { axis: Axis; canvas: HTMLCanvasElement; caption: HTMLElement; image?: ImageBitmap; key: string; }

const pane = document.createElement('div');
pane.className = 'planes';
const bar = document.createElement('div');
bar.className = 'row';
const channel = document.createElement('select');
channel.title = 'the channel the three planes show (its window and colour map are the panel\'s)';
bar.append('channel ', channel);
const row = document.createElement('div');
row.className = 'planes-row';
pane.append(bar, row);
const planes: Plane[] = (['z', 'y', 'x'] as Axis[]).map((axis) => {
  const fig = document.createElement('figure');
  const caption = document.createElement('figcaption');
  const canvas = document.createElement('canvas');
  canvas.dataset.axis = axis;
  fig.append(caption, canvas);
  row.append(fig);
  return { axis, canvas, caption, key: '' };
});
let cross: [number, number, number] = [0, 0, 0];

// The crosshair's voxel, for scripts and the end-to-end test.
export function crosshair(): [number, number, number] { return [...cross]; }

function view(p: Plane): SliceView {
  const d = studio.current().dataset!;
  const [w, h] = sliceShape(d.dims, p.axis);
  return { width: w, height: h, center: { x: w / 2, y: h / 2 }, zoom: 1, orient: studio.orientation(p.axis),
           pixel: pixelSize(d.spacing, d.display.geometry, p.axis) };
}

// The crosshair in a plane's pixels (core/slice.hpp: columns along the lower remaining axis).
function inPlane(axis: Axis): Point {
  return axis === 'z' ? { x: cross[0], y: cross[1] } : axis === 'y' ? { x: cross[0], y: cross[2] } : { x: cross[1], y: cross[2] };
}

function moveTo(axis: Axis, px: Point): void {
  if (axis === 'z') cross = [px.x, px.y, cross[2]];
  else if (axis === 'y') cross = [px.x, cross[1], px.y];
  else cross = [cross[0], px.x, px.y];
}

function draw(p: Plane): void {
  const ctx = p.canvas.getContext('2d')!, W = p.canvas.width, H = p.canvas.height, v = view(p);
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.fillStyle = '#111';
  ctx.fillRect(0, 0, W, H);
  if (p.image) {
    ctx.save();
    ctx.imageSmoothingEnabled = false;
    ctx.setTransform(...imageMatrix(v, W, H));
    ctx.drawImage(p.image, 0, 0, v.width, v.height);
    ctx.restore();
  }
  const c = pixelToCanvas(v, W, H, inPlane(p.axis)), gap = 6;
  ctx.strokeStyle = '#3ee07a';
  ctx.lineWidth = 1;
  ctx.beginPath();
  ctx.moveTo(0, c.y); ctx.lineTo(c.x - gap, c.y); ctx.moveTo(c.x + gap, c.y); ctx.lineTo(W, c.y);
  ctx.moveTo(c.x, 0); ctx.lineTo(c.x, c.y - gap); ctx.moveTo(c.x, c.y + gap); ctx.lineTo(c.x, H);
  ctx.stroke();
  const o = studio.orientation(p.axis), i = cross[at[p.axis]];
  studio.drawLetters(ctx, v, W, H, o.letters);
  p.caption.textContent = sliceLabel(studio.current().dataset!.display.axes[at[p.axis]], i) || `${o.plane || p.axis} ${p.axis} = ${i}`;
}

async function load(p: Plane): Promise<void> {
  const st = studio.current();
  if (!st.dataset || !channel.value) return;
  const look = studio.sliceLook(channel.value);
  const url = `${studio.datasetPath()}/slice?${query({ attribute: channel.value, axis: p.axis, index: cross[at[p.axis]], colormap: look.colormap, lo: look.lo, hi: look.hi })}`;
  p.key = url;
  draw(p);
  const r = await getBitmap(url).catch((e: Error) => { studio.status(`plane ${p.axis} failed: ${e.message}`, 'error'); return undefined; });
  if (r && p.key === url) { p.image = r.bitmap; draw(p); }
}

// The crosshair moved along `axis` only: that plane's slice changed, the others' lines moved.
function scrolled(axis: Axis): void {
  if (pane.hidden) return;
  for (const p of planes) if (p.axis === axis) void load(p); else draw(p);
}

function size(): void {
  const w = Math.max(120, Math.floor((row.clientWidth - 24) / 3)), h = Math.max(120, row.clientHeight - 30);
  for (const p of planes) { p.canvas.width = w; p.canvas.height = h; }
}

// Every plane, or (after the crosshair moved within `within`) the other two, whose slices
// changed, `within` itself only redrawn.
function reload(within?: Axis): void {
  if (pane.hidden || !studio.current().dataset) return;
  for (const p of planes) if (p.axis !== within) void load(p); else draw(p);
}

// The multipanel follows the crosshair along its own axis.
function follow(): void {
  const st = studio.current();
  if (st.index !== cross[at[st.axis]]) studio.setIndex(cross[at[st.axis]]);
}

for (const p of planes) {
  let dragging = false;
  const pick = (e: MouseEvent, moved: boolean) => {
    const r = p.canvas.getBoundingClientRect();
    const px = canvasToPixel(view(p), p.canvas.width, p.canvas.height,
      { x: ((e.clientX - r.left) * p.canvas.width) / r.width, y: ((e.clientY - r.top) * p.canvas.height) / r.height });
    if (!px) return;
    moveTo(p.axis, px);
    reload(p.axis);
    if (!moved) follow();
  };
  p.canvas.addEventListener('mousedown', (e) => { if (e.button === 0) { dragging = true; pick(e, true); } });
  p.canvas.addEventListener('mousemove', (e) => { if (dragging) pick(e, true); });
  window.addEventListener('mouseup', () => { if (dragging) { dragging = false; follow(); } });
  p.canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    const d = studio.current().dataset!, i = at[p.axis];
    cross[i] = Math.min(d.dims[i] - 1, Math.max(0, cross[i] + (e.deltaY > 0 ? 1 : -1)));
    scrolled(p.axis);
    follow();
  }, { passive: false });
}

channel.onchange = () => reload();
studio.on('dataset', () => {
  const d = studio.current().dataset!;
  channel.innerHTML = '';
  for (const a of d.attributes) channel.add(new Option(a.name, a.name));
  channel.value = d.context;
  cross = [Math.floor(d.dims[0] / 2), Math.floor(d.dims[1] / 2), Math.floor(d.dims[2] / 2)];
  for (const p of planes) p.image = undefined;
  reload();
});
studio.on('slice', () => {
  const st = studio.current();
  if (!st.dataset) return;
  if (cross[at[st.axis]] === st.index) return;
  cross[at[st.axis]] = st.index;
  scrolled(st.axis);
});
studio.on('view', () => reload());
studio.addParamTab('Planes', pane, () => { size(); reload(); });
