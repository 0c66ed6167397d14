import { describe, expect, it } from 'vitest';
import {
  CombinedTf, canvasToValue, contains, hexColor, histogramImage, hitEntry, logScale, outline, parseHex, passAll,
  polygonFromPoints, shapeFromDrag, tertiaryOpacity, tfForServer, translate, valueToCanvas, withBox,
} from '../src/combined-model';
import { namesOf, specOf } from '../src/derive-model';

const r = { x: [0, 1] as [number, number], y: [0, 0.5] as [number, number] };
const c = { width: 300, height: 300 };

describe('joint histogram mapping', () => {
  it('maps value space onto the canvas with y up, and back', () => {
    expect(valueToCanvas(r, c, 0, 0)).toEqual([0, 300]);
    expect(valueToCanvas(r, c, 1, 0.5)).toEqual([300, 0]);
    expect(valueToCanvas(r, c, 0.25, 0.125)).toEqual([75, 225]);
    expect(canvasToValue(r, c, 75, 225)).toEqual([0.25, 0.125]);
  });
  it('log-scales counts so that the largest is 1 and zero stays 0', () => {
    const t = logScale([0, 1, 9, 99], 99);
    expect(t[0]).toBe(0);
    expect(t[3]).toBe(1);
    expect(t[2]).toBeCloseTo(Math.log(10) / Math.log(100), 12);
    expect(t[1]).toBeCloseTo(Math.log(2) / Math.log(100), 12);
  });
  it('draws the highest y bin in the image top row', () => {
    // 2x2 bins: only (bx 1, by 1) is non-zero -> pixel (1, 0) of the image.
    const px = histogramImage([0, 0, 0, 5], 2, 5);
    const alpha = [3, 7, 11, 15].map((o) => px[o]);
    expect(alpha).toEqual([255, 255, 255, 255]);
    const lit = [0, 1, 2, 3].map((i) => px[4 * i] + px[4 * i + 1] + px[4 * i + 2] > 0);
    expect(lit).toEqual([false, true, false, false]);
  });
});

describe('widgets', () => {
  it('makes rectangles, inscribed ellipses and triangles from a drag in any direction', () => {
    expect(shapeFromDrag('rectangle', [0.8, 0.1], [0.2, 0.3])).toEqual({ shape: 'rectangle', min: [0.2, 0.1], max: [0.8, 0.3] });
    expect(shapeFromDrag('ellipse', [0.25, 0.5], [0.75, 1])).toEqual({ shape: 'ellipse', center: [0.5, 0.75], radii: [0.25, 0.25], angle: 0 });
    expect(shapeFromDrag('triangle', [0, 0], [1, 2])).toEqual({ shape: 'triangle', vertices: [[0, 0], [1, 0], [0.5, 2]] });
    expect(shapeFromDrag('rectangle', [0.2, 0.1], [0.2, 0.4])).toBeNull();
  });
  it('closes a lasso without repeated points', () => {
    expect(polygonFromPoints([[0, 0], [0, 0], [1, 0], [1, 1], [0, 0]])).toEqual({ shape: 'polygon', vertices: [[0, 0], [1, 0], [1, 1]] });
    expect(polygonFromPoints([[0, 0], [1, 1]])).toBeNull();
  });
  it('tests containment with each shape rule', () => {
    const rect = shapeFromDrag('rectangle', [0, 0], [2, 1])!;
    expect(contains(rect, 2, 1)).toBe(true);  // the boundary belongs to it (t = 0)
    expect(contains(rect, 2.01, 0.5)).toBe(false);
    const ell = { shape: 'ellipse' as const, center: [0, 0] as [number, number], radii: [2, 1] as [number, number], angle: 90 };
    expect(contains(ell, 0, 1.9)).toBe(true);   // the long radius turned onto y
    expect(contains(ell, 1.5, 0)).toBe(false);
    const tri = shapeFromDrag('triangle', [0, 0], [2, 2])!;
    expect(contains(tri, 1, 1.9)).toBe(true);
    expect(contains(tri, 0.2, 1.5)).toBe(false);
    // An L-shaped lasso: the notch is outside.
    const l = polygonFromPoints([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]])!;
    expect(contains(l, 0.5, 1.5)).toBe(true);
    expect(contains(l, 1.5, 1.5)).toBe(false);
  });
  it('moves every shape by the drag and outlines an ellipse as a 64-gon', () => {
    expect(translate(shapeFromDrag('rectangle', [0, 0], [1, 1])!, 0.5, -1)).toEqual({ shape: 'rectangle', min: [0.5, -1], max: [1.5, 0] });
    const e = shapeFromDrag('ellipse', [0, 0], [2, 2])!;
    expect(translate(e, 1, 1)).toMatchObject({ center: [2, 2] });
    const o = outline(e);
    expect(o).toHaveLength(64);
    expect(o[0][0]).toBeCloseTo(2, 12);
    expect(o[16][1]).toBeCloseTo(2, 12);
  });
});

function tf(): CombinedTf {
  const w = (x0: number, x1: number) => ({ ...shapeFromDrag('rectangle', [x0, 0], [x1, 1])!, color: [1, 0, 0] as [number, number, number], opacity: 1, falloff: 0 });
  return {
    mvtf_tf: 1, kind: 'combined', name: '', bins: 256, primary: { name: 'mean' }, secondary: { name: 'stddev' },
    groups: [{ id: 7, name: 'b', color: [0, 0, 1] }, { id: 3, name: 'a', color: [1, 0, 0] }, { id: 9, name: 'unused', color: [0, 1, 0] }],
    entries: [{ group: 7, widget: w(0, 2), tertiary: passAll('size') }, { group: 3, widget: w(1, 3), tertiary: passAll('size') }],
  };
}

describe('combined TF', () => {
  it('picks the topmost (last) entry under the cursor', () => {
    expect(hitEntry(tf(), 1.5, 0.5)).toBe(1);
    expect(hitEntry(tf(), 0.5, 0.5)).toBe(0);
    expect(hitEntry(tf(), 5, 0.5)).toBe(-1);
  });
  it('sends only the groups its entries use, ascending', () => {
    expect(tfForServer(tf()).groups.map((g) => g.id)).toEqual([3, 7]);
  });
  it('edits the tertiary TF as boxes and evaluates its opacity', () => {
    const all = passAll('occlusion');
    expect(tertiaryOpacity(all, -100)).toBe(1);
    const one = withBox(all, 0.6, 0.4, false);
    expect(one).toEqual({ attribute: { name: 'occlusion' }, points: [], widgets: [{ shape: 'box', lo: 0.4, hi: 0.6, color: [1, 1, 1], opacity: 1 }] });
    const two = withBox(one, 0.8, 0.9, true);
    expect(two.widgets).toHaveLength(2);
    expect([0.3, 0.5, 0.7, 0.85].map((v) => tertiaryOpacity(two, v))).toEqual([0, 1, 0, 1]);
    const ramp = { attribute: { name: 'x' }, widgets: [], points: [{ value: 0, color: [1, 1, 1] as [number, number, number], opacity: 0 }, { value: 1, color: [1, 1, 1] as [number, number, number], opacity: 1 }] };
    expect(tertiaryOpacity(ramp, 0.25)).toBeCloseTo(0.25, 12);
    expect(tertiaryOpacity(ramp, 2)).toBe(1);
  });
  it('round-trips colours through #rrggbb', () => {
    expect(hexColor([1, 0.5, 0])).toBe('#ff8000');
    expect(parseHex('#ff8000')).toEqual([1, 128 / 255, 0]);
  });
});

describe('derive requests', () => {
  it('writes the spec the server parses and the optional names', () => {
    expect(specOf('stats', ' conf=0.1, rmax=6 ')).toBe('stats:conf=0.1,rmax=6');
    expect(specOf('gradmag', '')).toBe('gradmag');
    expect(namesOf(' size_mid , size_hi,')).toEqual(['size_mid', 'size_hi']);
    expect(namesOf('')).toEqual([]);
  });
});
