import { describe, expect, it } from 'vitest';
import { AxisWidget, axisProfile } from '../src/pcp';
import { editAxisWidget, editPairWidget, hitAxisWidget, hitPairWidget, pairHandles, PairWidget } from '../src/widget-edit';

const box: AxisWidget = { axis: 'a', shape: 'box', lo: 2, hi: 6 };
const tent: AxisWidget = { axis: 'a', shape: 'tent', lo: 0, hi: 4 };
const gauss: AxisWidget = { axis: 'a', shape: 'gaussian', lo: 1, hi: 7 };

describe('axis widget hit test', () => {
  it('grabs the nearest edge within the tolerance, else the inside; other axes and outside miss', () => {
    const w = [box];
    expect(hitAxisWidget(w, 'a', 2.3, 0.5)).toEqual({ index: 0, handle: 'lo' });
    expect(hitAxisWidget(w, 'a', 1.6, 0.5)).toEqual({ index: 0, handle: 'lo' });  // just outside the edge
    expect(hitAxisWidget(w, 'a', 5.8, 0.5)).toEqual({ index: 0, handle: 'hi' });
    expect(hitAxisWidget(w, 'a', 4, 0.5)).toEqual({ index: 0, handle: 'move' });
    expect(hitAxisWidget(w, 'a', 1.4, 0.5)).toBeNull();
    expect(hitAxisWidget(w, 'b', 4, 0.5)).toBeNull();
  });
  it("a tent's apex is a handle; a narrow widget keeps its middle movable; the topmost wins", () => {
    expect(hitAxisWidget([tent], 'a', 2.2, 0.5)).toEqual({ index: 0, handle: 'peak' });
    expect(hitAxisWidget([{ ...tent, peak: 3 }], 'a', 2.2, 0.5)).toEqual({ index: 0, handle: 'move' });
    const narrow: AxisWidget = { axis: 'a', shape: 'box', lo: 0, hi: 1 };  // edge tolerance 0.25
    expect(hitAxisWidget([narrow], 'a', 0.5, 0.5)).toEqual({ index: 0, handle: 'move' });
    expect(hitAxisWidget([narrow], 'a', 0.2, 0.5)).toEqual({ index: 0, handle: 'lo' });
    expect(hitAxisWidget([box, { ...box, lo: 3, hi: 9 }], 'a', 4, 0.1)).toEqual({ index: 1, handle: 'move' });
  });
});

describe('axis widget edits', () => {
  const range: [number, number] = [0, 10];
  it('moves keep the width and stay inside the range', () => {
    expect(editAxisWidget(box, 'move', 1.5, range, 0.1)).toEqual({ ...box, lo: 3.5, hi: 7.5 });
    expect(editAxisWidget(box, 'move', 9, range, 0.1)).toEqual({ ...box, lo: 6, hi: 10 });
    expect(editAxisWidget(box, 'move', -5, range, 0.1)).toEqual({ ...box, lo: 0, hi: 4 });
    expect(editAxisWidget({ ...tent, peak: 1 }, 'move', 2, range, 0.1)).toEqual({ ...tent, lo: 2, hi: 6, peak: 3 });
  });
  it('edges move alone, no closer than the minimum width nor outside the range', () => {
    expect(editAxisWidget(box, 'lo', -1, range, 0.1)).toEqual({ ...box, lo: 1 });
    expect(editAxisWidget(box, 'lo', 10, range, 0.5)).toEqual({ ...box, lo: 5.5 });
    expect(editAxisWidget(box, 'hi', 20, range, 0.1)).toEqual({ ...box, hi: 10 });
    expect(editAxisWidget({ ...tent, peak: 3 }, 'hi', -2, range, 0.1)).toEqual({ ...tent, hi: 2, peak: 2 });  // apex follows in
  });
  it("a tent's apex moves between its feet and shapes the profile", () => {
    const t = editAxisWidget(tent, 'peak', 1, range, 0.1);
    expect(t).toEqual({ ...tent, peak: 3 });
    expect(editAxisWidget(tent, 'peak', 5, range, 0.1).peak).toBe(4);
    expect(axisProfile(t, 3)).toBe(1);
    expect(axisProfile(t, 1.5)).toBe(0.5);
    expect(axisProfile(t, 3.5)).toBe(0.5);
  });
  it("a Gaussian's edges scale σ about its fixed centre", () => {
    expect(editAxisWidget(gauss, 'hi', 1.5, range, 0.1)).toEqual({ ...gauss, lo: -0.5, hi: 8.5 });  // σ 1 -> 1.5
    expect(editAxisWidget(gauss, 'lo', 1, range, 0.1)).toEqual({ ...gauss, lo: 2, hi: 6 });
    expect(editAxisWidget(gauss, 'lo', 10, range, 1)).toEqual({ ...gauss, lo: 3.5, hi: 4.5 });
  });
});

describe('pair widgets', () => {
  const rect: PairWidget = { shape: 'rectangle', min: [1, 1], max: [3, 2], opacity: 1 };
  const tri: PairWidget = { shape: 'triangle', vertices: [[2, 5], [1, 1], [3, 1]], opacity: 1 };
  const toPx = (p: [number, number]): [number, number] => [p[0] * 10, 100 - p[1] * 10];  // 10 px per unit, y down

  it('handles: rectangle corners counter-clockwise from min, triangle vertices', () => {
    expect(pairHandles(rect)).toEqual([[1, 1], [3, 1], [3, 2], [1, 2]]);
    expect(pairHandles(tri)).toEqual([[2, 5], [1, 1], [3, 1]]);
  });
  it('hit test: a handle within the pixel tolerance, else the inside, topmost first', () => {
    expect(hitPairWidget([rect], [3.3, 2.2], toPx, 4)).toEqual({ index: 0, handle: { kind: 'vertex', vertex: 2 } });
    expect(hitPairWidget([rect], [2, 1.5], toPx, 4)).toEqual({ index: 0, handle: { kind: 'move' } });
    expect(hitPairWidget([rect], [3.5, 2.5], toPx, 4)).toBeNull();
    expect(hitPairWidget([rect, tri], [2, 1.5], toPx, 4)).toEqual({ index: 1, handle: { kind: 'move' } });
    expect(hitPairWidget([rect, tri], [1.1, 1.1], toPx, 4)).toEqual({ index: 1, handle: { kind: 'vertex', vertex: 1 } });
  });
  it('a move translates, a corner drags against the opposite one, a vertex moves alone', () => {
    expect(editPairWidget(rect, { kind: 'move' }, [0.5, -1])).toEqual({ shape: 'rectangle', min: [1.5, 0], max: [3.5, 1], opacity: 1 });
    expect(editPairWidget(rect, { kind: 'vertex', vertex: 2 }, [1, 1])).toEqual({ shape: 'rectangle', min: [1, 1], max: [4, 3], opacity: 1 });
    // Corner 1 dragged past the left edge: the rectangle flips, corner 3 (1, 2) stays.
    expect(editPairWidget(rect, { kind: 'vertex', vertex: 1 }, [-3, 0])).toEqual({ shape: 'rectangle', min: [0, 1], max: [1, 2], opacity: 1 });
    expect(editPairWidget(rect, { kind: 'vertex', vertex: 0 }, [2, 0])).toBe(rect);  // zero width
    expect(editPairWidget(tri, { kind: 'vertex', vertex: 0 }, [1, -1])).toEqual({ shape: 'triangle', vertices: [[3, 4], [1, 1], [3, 1]], opacity: 1 });
    expect(editPairWidget(tri, { kind: 'move' }, [1, 1])).toEqual({ shape: 'triangle', vertices: [[3, 6], [2, 2], [4, 2]], opacity: 1 });
    expect(tri).toEqual({ shape: 'triangle', vertices: [[2, 5], [1, 1], [3, 1]], opacity: 1 });  // the start is not changed
  });
});
