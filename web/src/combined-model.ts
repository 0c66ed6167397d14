// The combined 2D+1D editor's model (§3.1.3): the editor edits a CombinedTF as TF JSON
// (docs/tf-json.md, "combined") — the one TF model, which the server validates, compiles
// and classifies — plus the pure geometry the canvases need: value <-> canvas mapping of
// the joint histogram, log-scaled histogram images, widget shapes from drags, hit tests
// with the depth rules of src/mvtf/tf/widget2d.hpp, and 1D tertiary TFs. No DOM here, so
// vitest covers it (web/tests/combined.test.ts).

export type Rgb = [number, number, number];
export type Vec2 = [number, number];

export interface Rect2D { shape: 'rectangle'; min: Vec2; max: Vec2; }
export interface Ellipse2D { shape: 'ellipse'; center: Vec2; radii: Vec2; angle: number; }
export interface Triangle2D { shape: 'triangle'; vertices: [Vec2, Vec2, Vec2]; }
export interface Polygon2D { shape: 'polygon'; vertices: Vec2[]; }
export type Shape2D = Rect2D | Ellipse2D | Triangle2D | Polygon2D;
export type Widget2D = Shape2D & { color: Rgb; opacity: number; falloff: number };
export type ShapeKind = Shape2D['shape'];

export interface Box1D { shape: 'box'; lo: number; hi: number; color: Rgb; opacity: number; }
export interface Point1D { value: number; color: Rgb; opacity: number; }
export interface Tf1D { attribute: { name: string }; points: Point1D[]; widgets: Box1D[]; }

export interface TfGroup { id: number; name: string; color: Rgb; }
export interface CombinedEntry { group: number; widget: Widget2D; tertiary: Tf1D; }
export interface CombinedTf {
  mvtf_tf: 1; kind: 'combined'; name: string; bins: number;
  primary: { name: string }; secondary: { name: string };
  groups: TfGroup[]; entries: CombinedEntry[];
}

export interface Range2D { x: Vec2; y: Vec2; }
export interface Size { width: number; height: number; }

// Value space (x right, y up) over the histogram's ranges <-> canvas pixels (y down).
export function valueToCanvas(r: Range2D, c: Size, x: number, y: number): Vec2 {
  return [((x - r.x[0]) / (r.x[1] - r.x[0])) * c.width, (1 - (y - r.y[0]) / (r.y[1] - r.y[0])) * c.height];
}
export function canvasToValue(r: Range2D, c: Size, px: number, py: number): Vec2 {
  return [r.x[0] + (px / c.width) * (r.x[1] - r.x[0]), r.y[0] + (1 - py / c.height) * (r.y[1] - r.y[0])];
}

// log(1 + count) / log(1 + max): what the joint and tertiary histograms show, so the
// small classes (the spheres' few thousand voxels) stay visible beside the background.
export function logScale(counts: number[], max: number): number[] {
  const d = Math.log1p(Math.max(1, max));
  return counts.map((c) => Math.log1p(c) / d);
}

// A dark-to-bright ramp (black -> blue -> white) for the histogram image.
export function ramp(t: number): Rgb {
  const u = Math.min(1, Math.max(0, t));
  return u < 0.5 ? [0, Math.round(160 * u), Math.round(2 * u * 255)] : [Math.round((2 * u - 1) * 255), Math.round(80 + 175 * (2 * u - 1)), 255];
}

// RGBA pixels of a bins × bins joint histogram (counts x fastest, y up: row 0 of the image
// is the highest y bin).
export function histogramImage(counts: number[], bins: number, max: number): Uint8ClampedArray {
  const t = logScale(counts, max);
  const px = new Uint8ClampedArray(bins * bins * 4);
  for (let by = 0; by < bins; by++)
    for (let bx = 0; bx < bins; bx++) {
      const v = t[bx + bins * by];
      const [r, g, b] = v > 0 ? ramp(0.15 + 0.85 * v) : [0, 0, 0];
      const o = 4 * (bx + bins * (bins - 1 - by));
      px[o] = r; px[o + 1] = g; px[o + 2] = b; px[o + 3] = 255;
    }
  return px;
}

// The widget a drag from a to b (value space) draws: the rectangle with those corners, the
// ellipse inscribed in it, or the triangle with its base on the lower edge and its apex
// at the top centre. Degenerate drags give null.
export function shapeFromDrag(kind: Exclude<ShapeKind, 'polygon'>, a: Vec2, b: Vec2): Shape2D | null {
  const lo: Vec2 = [Math.min(a[0], b[0]), Math.min(a[1], b[1])];
  const hi: Vec2 = [Math.max(a[0], b[0]), Math.max(a[1], b[1])];
  if (!(hi[0] > lo[0]) || !(hi[1] > lo[1])) return null;
  if (kind === 'rectangle') return { shape: 'rectangle', min: lo, max: hi };
  if (kind === 'ellipse')
    return { shape: 'ellipse', center: [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2], radii: [(hi[0] - lo[0]) / 2, (hi[1] - lo[1]) / 2], angle: 0 };
  return { shape: 'triangle', vertices: [[lo[0], lo[1]], [hi[0], lo[1]], [(lo[0] + hi[0]) / 2, hi[1]]] };
}

// A lasso: the polygon of the drawn points, null with fewer than 3 distinct ones.
export function polygonFromPoints(points: Vec2[]): Polygon2D | null {
  const v: Vec2[] = [];
  for (const p of points) {
    const q = v[v.length - 1];
    if (!q || q[0] !== p[0] || q[1] !== p[1]) v.push([p[0], p[1]]);
  }
  if (v.length > 1 && v[0][0] === v[v.length - 1][0] && v[0][1] === v[v.length - 1][1]) v.pop();
  return v.length >= 3 ? { shape: 'polygon', vertices: v } : null;
}

function insidePolygon(v: Vec2[], x: number, y: number): boolean {
  let inside = false;
  for (let i = 0, j = v.length - 1; i < v.length; j = i++) {
    const [xi, yi] = v[i], [xj, yj] = v[j];
    if ((yi > y) !== (yj > y) && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) inside = !inside;
  }
  return inside;
}

// Whether (x, y) lies in the shape (depth t >= 0 in widget2d.hpp's terms; polygons by the
// even-odd rule).
export function contains(s: Shape2D, x: number, y: number): boolean {
  if (s.shape === 'rectangle') return x >= s.min[0] && x <= s.max[0] && y >= s.min[1] && y <= s.max[1];
  if (s.shape === 'ellipse') {
    const a = (-s.angle * Math.PI) / 180, dx = x - s.center[0], dy = y - s.center[1];
    const u = (dx * Math.cos(a) - dy * Math.sin(a)) / s.radii[0], w = (dx * Math.sin(a) + dy * Math.cos(a)) / s.radii[1];
    return u * u + w * w <= 1;
  }
  if (s.shape === 'triangle') {
    const [[x1, y1], [x2, y2], [x3, y3]] = s.vertices;
    const det = (y2 - y3) * (x1 - x3) + (x3 - x2) * (y1 - y3);
    const l1 = ((y2 - y3) * (x - x3) + (x3 - x2) * (y - y3)) / det;
    const l2 = ((y3 - y1) * (x - x3) + (x1 - x3) * (y - y3)) / det;
    return l1 >= 0 && l2 >= 0 && 1 - l1 - l2 >= 0;
  }
  return insidePolygon(s.vertices, x, y);
}

export function translate<S extends Shape2D>(s: S, dx: number, dy: number): S {
  const m = (p: Vec2): Vec2 => [p[0] + dx, p[1] + dy];
  if (s.shape === 'rectangle') return { ...s, min: m(s.min), max: m(s.max) };
  if (s.shape === 'ellipse') return { ...s, center: m(s.center) };
  if (s.shape === 'triangle') return { ...s, vertices: s.vertices.map(m) as [Vec2, Vec2, Vec2] };
  return { ...s, vertices: s.vertices.map(m) };
}

// The outline to draw, in value space (an ellipse as a 64-gon).
export function outline(s: Shape2D): Vec2[] {
  if (s.shape === 'rectangle') return [[s.min[0], s.min[1]], [s.max[0], s.min[1]], [s.max[0], s.max[1]], [s.min[0], s.max[1]]];
  if (s.shape === 'ellipse') {
    const a = (s.angle * Math.PI) / 180, out: Vec2[] = [];
    for (let k = 0; k < 64; k++) {
      const t = (2 * Math.PI * k) / 64, u = s.radii[0] * Math.cos(t), w = s.radii[1] * Math.sin(t);
      out.push([s.center[0] + u * Math.cos(a) - w * Math.sin(a), s.center[1] + u * Math.sin(a) + w * Math.cos(a)]);
    }
    return out;
  }
  return s.vertices;
}

// The topmost entry whose widget holds (x, y): the last drawn wins, as it is drawn on top.
export function hitEntry(tf: CombinedTf, x: number, y: number): number {
  for (let i = tf.entries.length - 1; i >= 0; i--) if (contains(tf.entries[i].widget, x, y)) return i;
  return -1;
}

const WHITE: Rgb = [1, 1, 1];

// A tertiary TF that passes the whole C_j unchanged: one white, opaque point (tf-json.md).
export function passAll(attribute: string): Tf1D {
  return { attribute: { name: attribute }, points: [{ value: 0, color: WHITE, opacity: 1 }], widgets: [] };
}

// Boxes over [lo, hi] (white, opaque: the 2D widget's colour shows); `add` keeps the boxes
// there are, otherwise the box replaces the whole TF.
export function withBox(tf: Tf1D, lo: number, hi: number, add: boolean): Tf1D {
  const box: Box1D = { shape: 'box', lo: Math.min(lo, hi), hi: Math.max(lo, hi), color: WHITE, opacity: 1 };
  return { attribute: tf.attribute, points: [], widgets: add ? [...tf.widgets, box] : [box] };
}

// Opacity of the tertiary TF at v (boxes and points; opacity = max of the parts).
export function tertiaryOpacity(tf: Tf1D, v: number): number {
  let a = 0;
  for (const w of tf.widgets) if (v >= w.lo && v <= w.hi) a = Math.max(a, w.opacity);
  const p = tf.points;
  if (p.length === 1) a = Math.max(a, p[0].opacity);
  else if (p.length > 1) {
    if (v <= p[0].value) a = Math.max(a, p[0].opacity);
    else if (v >= p[p.length - 1].value) a = Math.max(a, p[p.length - 1].opacity);
    else for (let i = 1; i < p.length; i++) if (v <= p[i].value) {
      const t = (v - p[i - 1].value) / (p[i].value - p[i - 1].value);
      a = Math.max(a, p[i - 1].opacity + t * (p[i].opacity - p[i - 1].opacity));
      break;
    }
  }
  return a;
}

export function hexColor(c: Rgb): string {
  return '#' + c.map((v) => Math.round(Math.min(1, Math.max(0, v)) * 255).toString(16).padStart(2, '0')).join('');
}
export function parseHex(s: string): Rgb {
  const n = parseInt(s.slice(1), 16);
  return [((n >> 16) & 255) / 255, ((n >> 8) & 255) / 255, (n & 255) / 255];
}

// The TF sent to the server: only the groups some entry uses, ascending by id, so the
// group manager shows no empty groups.
export function tfForServer(tf: CombinedTf): CombinedTf {
  const used = new Set(tf.entries.map((e) => e.group));
  return { ...tf, groups: tf.groups.filter((g) => used.has(g.id)).sort((a, b) => a.id - b.id) };
}
