// Editing the HDTF editor's widgets once drawn (§4.6.2: the user selects a widget, drags
// it, reshapes it by its handles, deletes it): hit tests and the move/resize maths, pure so
// vitest covers them (web/tests/widget-edit.test.ts). Axis widgets (pcp.ts AxisWidget) live
// in an axis' value units; pair widgets are TF JSON 2D widgets (docs/tf-json.md) whose
// containment and translation are the combined editor's (combined-model.ts), hit-tested
// with handle tolerances in canvas pixels through a value -> pixel map.

import { Shape2D, Vec2, contains, translate } from './combined-model';
import { AxisWidget } from './pcp';

// ---------------------------------------------------------------- axis widgets

// lo / hi: the box's edges, the tent's feet, the Gaussian's ±3σ (resized symmetrically
// about its centre); peak: the tent's apex; move: the whole widget.
export type AxisHandle = 'lo' | 'hi' | 'peak' | 'move';
export interface AxisHit { index: number; handle: AxisHandle; }

// The tent's apex: its own, else the middle.
export function tentPeak(w: AxisWidget): number { return w.peak ?? (w.lo + w.hi) / 2; }

// The widget of `axis` under value v, topmost (last drawn) first, with the handle the
// press grabs: the nearest edge (or tent apex) within `tol` value units — at most a quarter
// of the widget's width, so a narrow widget can still be moved — else its inside.
export function hitAxisWidget(widgets: AxisWidget[], axis: string, v: number, tol: number): AxisHit | null {
  for (let i = widgets.length - 1; i >= 0; i--) {
    const w = widgets[i];
    if (w.axis !== axis) continue;
    const t = Math.min(tol, (w.hi - w.lo) / 4);
    if (v < w.lo - t || v > w.hi + t) continue;
    const handles: [AxisHandle, number][] = [['lo', w.lo], ['hi', w.hi]];
    if (w.shape === 'tent') handles.push(['peak', tentPeak(w)]);
    let best: AxisHit = { index: i, handle: 'move' }, dist = t;
    for (const [h, at] of handles) {
      const d = Math.abs(v - at);
      if (d <= dist) { dist = d; best = { index: i, handle: h }; }
    }
    return best;
  }
  return null;
}

// The widget `start` (as the drag began) after dragging `handle` by `d` value units, kept
// inside `range` and at least `minWidth` wide: a move keeps the width (and the tent's apex
// offset); an edge moves alone (the Gaussian's both edges, about its centre); the apex
// stays between the feet.
export function editAxisWidget(start: AxisWidget, handle: AxisHandle, d: number, range: [number, number], minWidth: number): AxisWidget {
  const w: AxisWidget = { ...start };
  const clamp = (v: number, a: number, b: number) => Math.min(b, Math.max(a, v));
  if (handle === 'move') {
    const width = start.hi - start.lo;
    const shift = width <= range[1] - range[0] ? clamp(d, range[0] - start.lo, range[1] - start.hi) : d;
    w.lo = start.lo + shift;
    w.hi = start.hi + shift;
    if (start.peak !== undefined) w.peak = start.peak + shift;
    return w;
  }
  if (handle === 'peak') {
    w.peak = clamp(tentPeak(start) + d, start.lo, start.hi);
    return w;
  }
  if (start.shape === 'gaussian') {
    const mid = (start.lo + start.hi) / 2;
    const half = Math.max(minWidth / 2, (start.hi - start.lo) / 2 + (handle === 'hi' ? d : -d));
    w.lo = mid - half;
    w.hi = mid + half;
    return w;
  }
  if (handle === 'lo') w.lo = clamp(start.lo + d, range[0], start.hi - minWidth);
  else w.hi = clamp(start.hi + d, start.lo + minWidth, range[1]);
  if (start.peak !== undefined) w.peak = clamp(start.peak, w.lo, w.hi);
  return w;
}

// ---------------------------------------------------------------- pair widgets

export type PairWidget = Shape2D & { opacity?: number };
// vertex k: a rectangle's corner (0 = min, 1 = (max x, min y), 2 = max, 3 = (min x, max y)),
// a triangle's or lasso's vertex; move: the whole widget.
export type PairHandle = { kind: 'vertex'; vertex: number } | { kind: 'move' };
export interface PairHit { index: number; handle: PairHandle; }

// A widget's handles in value space.
export function pairHandles(w: PairWidget): Vec2[] {
  if (w.shape === 'rectangle') return [[w.min[0], w.min[1]], [w.max[0], w.min[1]], [w.max[0], w.max[1]], [w.min[0], w.max[1]]];
  if (w.shape === 'ellipse') return [];
  return w.vertices;
}

// The widget under value point p, topmost first: its handle nearest to p within `tolPx`
// pixels (through `toPx`, value -> canvas), else the widget whose inside holds p.
export function hitPairWidget(widgets: PairWidget[], p: Vec2, toPx: (q: Vec2) => Vec2, tolPx: number): PairHit | null {
  const [px, py] = toPx(p);
  for (let i = widgets.length - 1; i >= 0; i--) {
    let vertex = -1, dist = tolPx;
    pairHandles(widgets[i]).forEach((h, k) => {
      const [hx, hy] = toPx(h);
      const d = Math.hypot(hx - px, hy - py);
      if (d <= dist) { dist = d; vertex = k; }
    });
    if (vertex >= 0) return { index: i, handle: { kind: 'vertex', vertex } };
    if (contains(widgets[i], p[0], p[1])) return { index: i, handle: { kind: 'move' } };
  }
  return null;
}

// The widget `start` after dragging `handle` by d (value units): moved whole; a rectangle's
// corner dragged against the fixed opposite corner (min/max re-sorted, so dragging past it
// flips the rectangle; a zero-width or zero-height result keeps `start`); a vertex moved.
export function editPairWidget<W extends PairWidget>(start: W, handle: PairHandle, d: Vec2): W {
  if (handle.kind === 'move') return translate(start, d[0], d[1]);
  if (start.shape === 'rectangle') {
    const corners = pairHandles(start);
    const c = corners[handle.vertex], o = corners[(handle.vertex + 2) % 4];
    const moved: Vec2 = [c[0] + d[0], c[1] + d[1]];
    if (moved[0] === o[0] || moved[1] === o[1]) return start;
    return { ...start, min: [Math.min(moved[0], o[0]), Math.min(moved[1], o[1])], max: [Math.max(moved[0], o[0]), Math.max(moved[1], o[1])] };
  }
  if (start.shape === 'ellipse') return start;
  const vertices = start.vertices.map((v, k): Vec2 => (k === handle.vertex ? [v[0] + d[0], v[1] + d[1]] : [v[0], v[1]]));
  return { ...start, vertices } as W;
}
