// Parallel coordinates from the server's PCP geometry (analysis/pcp.hpp, pcp_to_json: one
// quad per non-zero joint-histogram bin, intensity log(1 + v) / log(1 + Σv), eq. 4.2), and
// the HDTF edits done in the browser on TF JSON (docs/tf-json.md "hdtf"): 1D widgets on
// the axes (brush, tent, Gaussian) that shape every pair map touching the axis, and 2D
// widgets on a pair. Pure geometry here (unit-tested); hdtf.ts draws and handles input.

export interface PcpAxisJson { name: string; range: [number, number]; histogram: number[]; }
export interface PcpLayerJson {
  name: string; color: [number, number, number]; group: number;
  pair: number[]; from: number[]; to: number[]; count: number[]; intensity: number[];
}
export interface PcpJson { bins: number; axes: PcpAxisJson[]; layers: PcpLayerJson[]; }

export interface PcpLayout { width: number; height: number; left: number; right: number; top: number; bottom: number; }

export function axisX(l: PcpLayout, k: number, n: number): number {
  return n <= 1 ? l.left : l.left + ((l.width - l.left - l.right) * k) / (n - 1);
}
// Bin b's centre on an axis (bin 0 at the bottom).
export function binY(l: PcpLayout, b: number, bins: number): number {
  return l.height - l.bottom - ((b + 0.5) / bins) * (l.height - l.top - l.bottom);
}
export function valueY(l: PcpLayout, v: number, range: [number, number]): number {
  const t = range[1] > range[0] ? (v - range[0]) / (range[1] - range[0]) : 0;
  return l.height - l.bottom - t * (l.height - l.top - l.bottom);
}
export function yValue(l: PcpLayout, y: number, range: [number, number]): number {
  const t = (l.height - l.bottom - y) / (l.height - l.top - l.bottom);
  return range[0] + Math.min(1, Math.max(0, t)) * (range[1] - range[0]);
}

// Histogram bar lengths, log-scaled: log(1 + c) / log(1 + max).
export function logBars(h: number[]): number[] {
  const m = Math.max(0, ...h);
  return h.map((c) => (m > 0 ? Math.log1p(c) / Math.log1p(m) : 0));
}

// ---------------------------------------------------------------- axis widgets (§4.6.2)

export type AxisShape = 'box' | 'tent' | 'gaussian';
// peak: a tent's apex (the middle when absent; the user may drag it off-centre).
export interface AxisWidget { axis: string; shape: AxisShape; lo: number; hi: number; peak?: number; }

// Opacity of a 1D widget at v: box 1 on [lo, hi]; tent 0 at the ends, 1 at its peak;
// Gaussian with mean the middle and sigma a sixth of the width (±3σ = the widget).
export function axisProfile(w: AxisWidget, v: number): number {
  if (v < w.lo || v > w.hi) return 0;
  const mid = (w.lo + w.hi) / 2, half = (w.hi - w.lo) / 2;
  if (w.shape === 'box' || half <= 0) return 1;
  if (w.shape === 'tent') {
    const p = w.peak ?? mid;
    return v <= p ? (p > w.lo ? (v - w.lo) / (p - w.lo) : 1) : (w.hi > p ? (w.hi - v) / (w.hi - p) : 1);
  }
  const sigma = half / 3;
  return Math.exp(-0.5 * ((v - mid) / sigma) ** 2);
}

// The opacity an axis' widgets give value v: their maximum, 1 when the axis has none.
export function axisOpacity(widgets: AxisWidget[], axis: string, v: number): number {
  const mine = widgets.filter((w) => w.axis === axis);
  return mine.length ? Math.max(...mine.map((w) => axisProfile(w, v))) : 1;
}

export interface HdAxisJson { name: string; range?: [number, number]; locked?: boolean; }
export interface PairMapJson { all?: boolean; widgets?: unknown[]; raster?: [number, number, number][]; }
export interface HdGroupJson { id: number; name: string; color: [number, number, number]; opacity?: number; pairs: PairMapJson[]; }
export interface HdtfJson { mvtf_tf: 1; kind: 'hdtf'; name?: string; bins?: number; axes: HdAxisJson[]; groups: HdGroupJson[]; }

// The HDTF with every group's pair rasters multiplied by the axis widgets' opacities at
// the bin centres (bins with opacity 0 dropped), axes locked as `locked` says. `ranges`
// gives each axis' quantization range (the TF's own or the dataset's).
export function shapeHdtf(base: HdtfJson, widgets: AxisWidget[], locked: Set<string>,
                          ranges: Record<string, [number, number]>): HdtfJson {
  const bins = base.bins ?? 256;
  const centre = (axis: HdAxisJson, b: number) => {
    const r = axis.range ?? ranges[axis.name];
    return r[0] + ((b + 0.5) / bins) * (r[1] - r[0]);
  };
  const tf: HdtfJson = { ...base, axes: base.axes.map((a) => ({ ...a, locked: locked.has(a.name) })) };
  tf.groups = base.groups.map((g) => ({
    ...g,
    pairs: g.pairs.map((p, i) => {
      if (!p.raster) return p;
      const ax = base.axes[i], ay = base.axes[i + 1];
      const raster: [number, number, number][] = [];
      for (const [bx, by, o] of p.raster) {
        const v = o * axisOpacity(widgets, ax.name, centre(ax, bx)) * axisOpacity(widgets, ay.name, centre(ay, by));
        if (v > 0) raster.push([bx, by, Math.min(1, v)]);
      }
      return { ...p, raster };
    }),
  }));
  return tf;
}

// ---------------------------------------------------------------- pair widgets (§4.6.2)

export type PairShape = 'rectangle' | 'triangle' | 'polygon';
// A 2D widget of docs/tf-json.md from a drag (start, end) or a freehand outline, in value
// units: rectangle = the drag's box; triangle = apex at the start, base along the end's
// row; polygon = the outline (the lasso).
export function pairWidget(shape: PairShape, points: [number, number][]): Record<string, unknown> | null {
  if (points.length < 2) return null;
  const [a, b] = [points[0], points[points.length - 1]];
  if (shape === 'rectangle') {
    if (a[0] === b[0] || a[1] === b[1]) return null;
    return { shape, min: [Math.min(a[0], b[0]), Math.min(a[1], b[1])], max: [Math.max(a[0], b[0]), Math.max(a[1], b[1])], opacity: 1 };
  }
  if (shape === 'triangle') {
    const half = Math.abs(b[0] - a[0]);
    if (half === 0 || a[1] === b[1]) return null;
    return { shape, vertices: [a, [a[0] - half, b[1]], [a[0] + half, b[1]]], opacity: 1 };
  }
  return points.length >= 3 ? { shape: 'polygon', vertices: points, opacity: 1 } : null;
}

// ---------------------------------------------------------------- Gaussian widgets (§4.6.3)

export type Mat2 = [[number, number], [number, number]];

// The unit-Mahalanobis ellipse of a covariance (eqs. 4.11–4.12): radii √λ along the
// eigenvectors; angle of the first radius in radians.
export function ellipseOf(c: Mat2): { r1: number; r2: number; angle: number } {
  const a = c[0][0], b = c[0][1], d = c[1][1];
  const tr = (a + d) / 2, det = a * d - b * b;
  const disc = Math.sqrt(Math.max(0, tr * tr - det));
  const l1 = tr + disc, l2 = Math.max(0, tr - disc);
  const angle = Math.abs(b) < 1e-300 ? (a >= d ? 0 : Math.PI / 2) : Math.atan2(l1 - a, b);
  return { r1: Math.sqrt(l1), r2: Math.sqrt(l2), angle };
}

// R(θ) S Σ Sᵀ R(θ)ᵀ: a covariance rotated by `angle` (radians) and scaled by `scale`.
export function transformCovariance(c: Mat2, angle: number, scale: number): Mat2 {
  const co = Math.cos(angle), si = Math.sin(angle);
  const r = [[co, -si], [si, co]];
  const m = (x: number[][], y: number[][]) => [0, 1].map((i) => [0, 1].map((j) => x[i][0] * y[0][j] + x[i][1] * y[1][j]));
  const rt = [[co, si], [-si, co]];
  const out = m(m(r, c), rt).map((row) => row.map((v) => v * scale * scale));
  const sym = (out[0][1] + out[1][0]) / 2;
  return [[out[0][0], sym], [sym, out[1][1]]];
}
