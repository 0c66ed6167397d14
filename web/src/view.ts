// Pure geometry and value mapping shared by the slice panels (unit-tested in tests/).
//
// Image coordinates are continuous with pixel (x, y) covering [x, x+1) × [y, y+1) — the
// server's slice layout (core/slice.hpp). On screen the image is oriented as the dataset's
// `orientation` says (core/orientation.hpp: superior up, the patient's left on the right):
// transposed first, then mirrored, with each pixel as wide and high as `pixel` says (mm, so a
// slice of a 1 x 1 x 3 mm grid keeps its anatomy's proportions). A panel shows the oriented
// image scaled by `fit * zoom` around the image point `center`, which sits at the canvas centre.

export interface Point { x: number; y: number; }

export interface Orientation { transpose: boolean; flip_x: boolean; flip_y: boolean; }
export const asStored: Orientation = { transpose: false, flip_x: false, flip_y: false };

export interface SliceView {
  width: number;   // image size in pixels
  height: number;
  center: Point;   // image point at the canvas centre
  zoom: number;    // 1 = the whole image fits the canvas
  orient?: Orientation;  // absent: as stored
  pixel?: [number, number];  // a pixel's width and height (absent: square)
}

// The oriented image's size on screen (before scaling).
export function screenShape(v: SliceView): [number, number] {
  const [px, py] = v.pixel ?? [1, 1], w = v.width * px, h = v.height * py;
  return v.orient?.transpose ? [h, w] : [w, h];
}

// A slice pixel's width and height in mm (core/slice.hpp's columns and rows), so anatomy keeps
// its proportions; square where the data is best seen in voxels (a survey's index geometry).
export function pixelSize(spacing: [number, number, number], geometry: 'physical' | 'index', axis: 'x' | 'y' | 'z'): [number, number] {
  if (geometry === 'index') return [1, 1];
  const s = spacing;
  return axis === 'x' ? [s[1], s[2]] : axis === 'y' ? [s[0], s[2]] : [s[0], s[1]];
}

// An axis's place in dims, spacing and a voxel (x, y, z).
export const axisIndex: Record<'x' | 'y' | 'z', number> = { x: 0, y: 1, z: 2 };

// Image point -> oriented screen point (unscaled) and back.
export function orientPoint(v: SliceView, p: Point): Point {
  const o = v.orient ?? asStored, [w, h] = screenShape(v), [px, py] = v.pixel ?? [1, 1];
  const q = o.transpose ? { x: p.y * py, y: p.x * px } : { x: p.x * px, y: p.y * py };
  return { x: o.flip_x ? w - q.x : q.x, y: o.flip_y ? h - q.y : q.y };
}

export function unorientPoint(v: SliceView, q: Point): Point {
  const o = v.orient ?? asStored, [w, h] = screenShape(v), [px, py] = v.pixel ?? [1, 1];
  const p = { x: o.flip_x ? w - q.x : q.x, y: o.flip_y ? h - q.y : q.y };
  return o.transpose ? { x: p.y / px, y: p.x / py } : { x: p.x / px, y: p.y / py };
}

export function fitScale(v: SliceView, canvasW: number, canvasH: number): number {
  const [w, h] = screenShape(v);
  return Math.min(canvasW / w, canvasH / h) * v.zoom;
}

export function imageToCanvas(v: SliceView, canvasW: number, canvasH: number, p: Point): Point {
  const s = fitScale(v, canvasW, canvasH), q = orientPoint(v, p), c = orientPoint(v, v.center);
  return { x: (q.x - c.x) * s + canvasW / 2, y: (q.y - c.y) * s + canvasH / 2 };
}

export function canvasToImage(v: SliceView, canvasW: number, canvasH: number, p: Point): Point {
  const s = fitScale(v, canvasW, canvasH), c = orientPoint(v, v.center);
  return unorientPoint(v, { x: (p.x - canvasW / 2) / s + c.x, y: (p.y - canvasH / 2) / s + c.y });
}

// The canvas transform (as CanvasRenderingContext2D.setTransform takes it) under which the
// image drawn at (0, 0, width, height) lands where imageToCanvas puts its points.
export function imageMatrix(v: SliceView, canvasW: number, canvasH: number): [number, number, number, number, number, number] {
  const o = imageToCanvas(v, canvasW, canvasH, { x: 0, y: 0 });
  const ex = imageToCanvas(v, canvasW, canvasH, { x: 1, y: 0 }), ey = imageToCanvas(v, canvasW, canvasH, { x: 0, y: 1 });
  return [ex.x - o.x, ex.y - o.y, ey.x - o.x, ey.y - o.y, o.x, o.y];
}

// The view after panning by a drag from canvas point `from` to `to`, `v0` the view when it began.
export function panBy(v0: SliceView, canvasW: number, canvasH: number, from: Point, to: Point): SliceView {
  const a = canvasToImage(v0, canvasW, canvasH, from), b = canvasToImage(v0, canvasW, canvasH, to);
  return { ...v0, center: { x: v0.center.x + a.x - b.x, y: v0.center.y + a.y - b.y } };
}

// The pixel under a canvas point, or null outside the image.
export function canvasToPixel(v: SliceView, canvasW: number, canvasH: number, p: Point): Point | null {
  const q = canvasToImage(v, canvasW, canvasH, p);
  const x = Math.floor(q.x), y = Math.floor(q.y);
  return x >= 0 && y >= 0 && x < v.width && y < v.height ? { x, y } : null;
}

// The canvas point at the centre of pixel (x, y).
export function pixelToCanvas(v: SliceView, canvasW: number, canvasH: number, px: Point): Point {
  return imageToCanvas(v, canvasW, canvasH, { x: px.x + 0.5, y: px.y + 0.5 });
}

// Zoom by `factor` keeping the image point under canvas point `at` fixed.
export function zoomAt(v: SliceView, canvasW: number, canvasH: number, at: Point, factor: number): SliceView {
  const zoom = Math.min(32, Math.max(0.25, v.zoom * factor));
  const before = canvasToImage(v, canvasW, canvasH, at);
  const next = { ...v, zoom };
  const after = canvasToImage(next, canvasW, canvasH, at);
  return { ...next, center: { x: v.center.x + before.x - after.x, y: v.center.y + before.y - after.y } };
}

// Slice shape along an axis, as core/slice.hpp lays it out.
export function sliceShape(dims: [number, number, number], axis: 'x' | 'y' | 'z'): [number, number] {
  if (axis === 'x') return [dims[1], dims[2]];
  if (axis === 'y') return [dims[0], dims[2]];
  return [dims[0], dims[1]];
}

export interface Window { lo: number; hi: number; }

// Contrast with the mouse wheel: the window narrows (steps > 0) or widens around its
// centre by 10 % per step, never below 1/1000 of the attribute's range.
export function scaleWindow(w: Window, steps: number, range: Window): Window {
  const c = (w.lo + w.hi) / 2;
  const minWidth = (range.hi - range.lo) / 1000 || 1e-6;
  const width = Math.max(minWidth, (w.hi - w.lo) * Math.pow(1.1, -steps));
  return { lo: c - width / 2, hi: c + width / 2 };
}

export function clamp(v: number, lo: number, hi: number): number {
  return Math.min(hi, Math.max(lo, v));
}

// A group's volume in millilitres: voxels times the voxel's mm³ (medical spacing is in mm).
export function volumeMl(voxels: number, spacing: [number, number, number]): number {
  return (voxels * spacing[0] * spacing[1] * spacing[2]) / 1000;
}

// Window/level by a right-drag, as in 3D Slicer: across the panel's width the window's width
// changes by the attribute's range (right: wider), across its height the level moves by the
// range (up: lower, so the image brightens). `w0` is the window when the drag began.
export function dragWindow(w0: Window, range: Window, dx: number, dy: number, W: number, H: number): Window {
  const span = range.hi - range.lo || 1;
  const width = Math.max(span / 1000, w0.hi - w0.lo + (dx / W) * span);
  const level = (w0.lo + w0.hi) / 2 + (dy / H) * span;
  return { lo: level - width / 2, hi: level + width / 2 };
}

// CT window presets as radiology reads them (width / level in Hounsfield units), for an
// attribute whose values span air to bone.
export const ctPresets: { name: string; width: number; level: number }[] = [
  { name: 'brain', width: 80, level: 40 },
  { name: 'subdural', width: 200, level: 75 },
  { name: 'soft tissue', width: 400, level: 40 },
  { name: 'lung', width: 1500, level: -600 },
  { name: 'bone', width: 1800, level: 400 },
];

export function looksLikeHounsfield(range: Window): boolean {
  return range.lo <= -900 && range.hi >= 1000;
}

export function presetWindow(p: { width: number; level: number }): Window {
  return { lo: p.level - p.width / 2, hi: p.level + p.width / 2 };
}

// A slice's name in the producer's numbering ("inline 122", "time 1400 ms"), or '' without one.
export function sliceLabel(a: { name: string; first: number; step: number; unit: string } | undefined, index: number): string {
  if (!a?.name) return '';
  const v = a.first + index * a.step;
  return `${a.name} ${Number.isInteger(v) ? v : Number(v.toPrecision(6))}${a.unit ? ` ${a.unit}` : ''}`;
}

// The vertical exaggeration a survey's slices open with: inline and crossline slices about
// as tall as they are wide (a crop of 23 x 18 traces x 75 samples is otherwise a thin strip),
// within 0.1 to 10, to two digits.
export function autoExaggeration(dims: [number, number, number]): number {
  const e = Math.sqrt(dims[0] * dims[1]) / dims[2];
  return Math.min(10, Math.max(0.1, Number(e.toPrecision(2))));
}
