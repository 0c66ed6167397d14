import { describe, expect, it } from 'vitest';
import { Coalescer } from '../src/coalesce';
import {
  HdtfJson, axisOpacity, axisProfile, axisX, binY, ellipseOf, logBars, pairWidget, shapeHdtf, transformCovariance, valueY, yValue,
} from '../src/pcp';

describe('PCP layout', () => {
  const l = { width: 300, height: 120, left: 10, right: 10, top: 10, bottom: 10 };
  it('spaces axes evenly and puts bin 0 at the bottom', () => {
    expect([0, 1, 2].map((k) => axisX(l, k, 3))).toEqual([10, 150, 290]);
    expect(binY(l, 0, 4)).toBe(97.5);
    expect(binY(l, 3, 4)).toBe(22.5);
  });
  it('maps values to y and back, clamped to the axis', () => {
    expect(valueY(l, 5, [0, 10])).toBe(60);
    expect(yValue(l, 60, [0, 10])).toBe(5);
    expect(yValue(l, 0, [0, 10])).toBe(10);
  });
  it('log-scales histogram bars', () => {
    expect(logBars([0, 1, 3])).toEqual([0, Math.log(2) / Math.log(4), 1]);
    expect(logBars([0, 0])).toEqual([0, 0]);
  });
});

describe('axis widgets', () => {
  it('box, tent and Gaussian profiles', () => {
    expect(axisProfile({ axis: 'a', shape: 'box', lo: 1, hi: 3 }, 2.9)).toBe(1);
    expect(axisProfile({ axis: 'a', shape: 'box', lo: 1, hi: 3 }, 3.1)).toBe(0);
    expect(axisProfile({ axis: 'a', shape: 'tent', lo: 0, hi: 4 }, 1)).toBe(0.5);
    expect(axisProfile({ axis: 'a', shape: 'gaussian', lo: 0, hi: 6 }, 4)).toBeCloseTo(Math.exp(-0.5), 12);
  });
  it('an axis without widgets passes everything; several take their maximum', () => {
    const w = [{ axis: 'a', shape: 'tent' as const, lo: 0, hi: 4 }, { axis: 'a', shape: 'box' as const, lo: 3, hi: 5 }];
    expect(axisOpacity(w, 'b', 100)).toBe(1);
    expect(axisOpacity(w, 'a', 3.5)).toBe(1);
    expect(axisOpacity(w, 'a', 1)).toBe(0.5);
  });
  it('shape the KDE rasters of the pairs touching the axis, dropping zeros, and lock axes', () => {
    const base: HdtfJson = {
      mvtf_tf: 1, kind: 'hdtf', bins: 4,
      axes: [{ name: 'a', range: [0, 4] }, { name: 'b', range: [0, 4] }, { name: 'c', range: [0, 4] }],
      groups: [{ id: 1, name: 'g', color: [1, 0, 0], pairs: [{ raster: [[0, 0, 1], [2, 1, 0.5]] }, { raster: [[1, 3, 0.8]] }] }],
    };
    // Box on b over [0, 2): bin centres 0.5 and 1.5 pass, 2.5 and 3.5 do not.
    const tf = shapeHdtf(base, [{ axis: 'b', shape: 'box', lo: 0, hi: 2 }], new Set(['c']), {});
    expect(tf.groups[0].pairs[0].raster).toEqual([[0, 0, 1], [2, 1, 0.5]]);  // b bins 0 and 1
    expect(tf.groups[0].pairs[1].raster).toEqual([[1, 3, 0.8]]);             // b bin 1
    expect(tf.axes.map((a) => a.locked)).toEqual([false, false, true]);
    const tent = shapeHdtf(base, [{ axis: 'a', shape: 'tent', lo: 0, hi: 4 }], new Set(), {});
    expect(tent.groups[0].pairs[0].raster).toEqual([[0, 0, 0.25], [2, 1, 0.5 * 0.75]]);
    expect(base.groups[0].pairs[0].raster).toEqual([[0, 0, 1], [2, 1, 0.5]]);  // the base is not changed
  });
});

describe('pair widgets', () => {
  it('rectangle from a drag in any direction, triangle with its apex at the start, lasso', () => {
    expect(pairWidget('rectangle', [[3, 1], [1, 4]])).toEqual({ shape: 'rectangle', min: [1, 1], max: [3, 4], opacity: 1 });
    expect(pairWidget('rectangle', [[1, 1], [1, 4]])).toBeNull();
    expect(pairWidget('triangle', [[2, 5], [3, 1]])).toEqual({ shape: 'triangle', vertices: [[2, 5], [1, 1], [3, 1]], opacity: 1 });
    expect(pairWidget('polygon', [[0, 0], [1, 0], [1, 1]])).toEqual({ shape: 'polygon', vertices: [[0, 0], [1, 0], [1, 1]], opacity: 1 });
    expect(pairWidget('polygon', [[0, 0], [1, 0]])).toBeNull();
  });
});

describe('Gaussian widgets', () => {
  it('ellipse radii and angle from the covariance', () => {
    const e = ellipseOf([[4, 0], [0, 1]]);
    expect([e.r1, e.r2, e.angle]).toEqual([2, 1, 0]);
    const r = ellipseOf([[2.5, 1.5], [1.5, 2.5]]);  // eigenvalues 4 and 1 along the diagonals
    expect(r.r1).toBeCloseTo(2, 12);
    expect(r.r2).toBeCloseTo(1, 12);
    expect(r.angle).toBeCloseTo(Math.PI / 4, 12);
  });
  it('rotating by 45° and scaling by 2 moves the eigenvectors and quadruples the eigenvalues', () => {
    const c = transformCovariance([[4, 0], [0, 1]], Math.PI / 4, 2);
    expect(c[0][0]).toBeCloseTo(10, 12);
    expect(c[0][1]).toBeCloseTo(6, 12);
    expect(c[1][1]).toBeCloseTo(10, 12);
    expect(ellipseOf(c).angle).toBeCloseTo(Math.PI / 4, 12);
  });
});

describe('coalescing', () => {
  it('sends the first value, then only the latest of those submitted meanwhile', async () => {
    const sent: number[] = [];
    let release: () => void = () => {};
    const c = new Coalescer<number, number>((v) => { sent.push(v); return new Promise((r) => { release = () => r(v * 10); }); });
    const a = c.submit(1), b = c.submit(2), d = c.submit(3);
    release();
    await a;
    await Promise.resolve();
    release();
    expect(await a).toBe(10);
    expect(await b).toBe(30);
    expect(await d).toBe(30);
    expect(sent).toEqual([1, 3]);
  });
  it('reports a failure and resolves with undefined, then goes on', async () => {
    const errors: string[] = [];
    const c = new Coalescer<number, number>(async (v) => { if (v < 0) throw new Error('bad'); return v; }, (e) => errors.push(e.message));
    expect(await c.submit(-1)).toBeUndefined();
    expect(await c.submit(4)).toBe(4);
    expect(errors).toEqual(['bad']);
  });
});
