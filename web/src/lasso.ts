// The slice lasso's state, independent of the DOM: anchors and the live-wire segments
// between them (segment i runs from anchor i to anchor i+1; when closed, the last one
// runs back to anchor 0), or a freehand outline.

import type { Point } from './view';

export class LassoState {
  anchors: Point[] = [];
  segments: Point[][] = [];
  closed = false;
  freehand = false;

  clear(): void {
    this.anchors = [];
    this.segments = [];
    this.closed = false;
    this.freehand = false;
  }

  // Every pixel drawn so far (what the next live-wire must not run through).
  drawn(): Point[] {
    return this.segments.flat();
  }

  // Index of the anchor within `radius` (image pixels) of p, nearest first; -1 if none.
  anchorNear(p: Point, radius: number): number {
    let best = -1, bestD = radius * radius;
    this.anchors.forEach((a, i) => {
      const d = (a.x - p.x) ** 2 + (a.y - p.y) ** 2;
      if (d <= bestD) { best = i; bestD = d; }
    });
    return best;
  }

  // True when a click at p should close the lasso: it lands on the first anchor and there
  // are at least three.
  closesAt(p: Point, radius: number): boolean {
    return !this.closed && this.anchors.length >= 3 && this.anchorNear(p, radius) === 0;
  }

  // True when a click at p lands on the last anchor (within `radius`): the second click of
  // a double-click, which closes the lasso and must not add an anchor on top of the last.
  repeatsLast(p: Point, radius: number): boolean {
    const a = this.anchors[this.anchors.length - 1];
    return !!a && (a.x - p.x) ** 2 + (a.y - p.y) ** 2 <= radius * radius;
  }

  // The segments touching anchor i: [incoming, outgoing] indices (-1 when absent).
  segmentsOf(i: number): [number, number] {
    const n = this.anchors.length;
    const incoming = i > 0 ? i - 1 : this.closed ? n - 1 : -1;
    const outgoing = i < this.segments.length ? i : -1;
    return [incoming, outgoing];
  }

  // The closed outline for display.
  outline(): Point[] {
    return this.freehand ? this.anchors : this.drawn();
  }
}

// Freehand input thinned to points at least `spacing` pixels apart, rounded to pixels,
// without consecutive duplicates; the last point may be dropped when it returns onto the
// first (the outline is closed anyway).
export function thinFreehand(points: Point[], spacing: number): Point[] {
  const out: Point[] = [];
  for (const p of points) {
    const q = { x: Math.floor(p.x), y: Math.floor(p.y) };
    const last = out[out.length - 1];
    if (!last || (q.x - last.x) ** 2 + (q.y - last.y) ** 2 >= spacing * spacing) out.push(q);
  }
  while (out.length > 1 && out[0].x === out[out.length - 1].x && out[0].y === out[out.length - 1].y) out.pop();
  return out;
}
