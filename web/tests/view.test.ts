import { describe, expect, it } from 'vitest';
import { canvasToImage, canvasToPixel, dragWindow, imageToCanvas, pixelToCanvas, scaleWindow, sliceShape, volumeMl, zoomAt } from '../src/view';

const v = { width: 200, height: 100, center: { x: 100, y: 50 }, zoom: 1 };

describe('slice view geometry', () => {
  it('fits the image to the canvas and centres it', () => {
    // 300x300 canvas, 200x100 image: scale 1.5, image spans y 75..225.
    expect(imageToCanvas(v, 300, 300, { x: 0, y: 0 })).toEqual({ x: 0, y: 75 });
    expect(imageToCanvas(v, 300, 300, { x: 200, y: 100 })).toEqual({ x: 300, y: 225 });
  });
  it('maps pixel centres both ways', () => {
    const c = pixelToCanvas(v, 300, 300, { x: 10, y: 20 });
    expect(c).toEqual({ x: 15.75, y: 105.75 });
    expect(canvasToPixel(v, 300, 300, c)).toEqual({ x: 10, y: 20 });
    expect(canvasToImage(v, 300, 300, c)).toEqual({ x: 10.5, y: 20.5 });
  });
  it('returns null outside the image', () => {
    expect(canvasToPixel(v, 300, 300, { x: 10, y: 10 })).toBeNull();
    expect(canvasToPixel(v, 300, 300, { x: 299.9, y: 224.9 })).toEqual({ x: 199, y: 99 });
  });
  it('zooms about the cursor', () => {
    const at = { x: 60, y: 120 };
    const before = canvasToImage(v, 300, 300, at);
    const z = zoomAt(v, 300, 300, at, 2);
    expect(z.zoom).toBe(2);
    const after = canvasToImage(z, 300, 300, at);
    expect(after.x).toBeCloseTo(before.x, 10);
    expect(after.y).toBeCloseTo(before.y, 10);
  });
  it('lays slices out as core/slice.hpp does', () => {
    expect(sliceShape([160, 216, 176], 'x')).toEqual([216, 176]);
    expect(sliceShape([160, 216, 176], 'y')).toEqual([160, 176]);
    expect(sliceShape([160, 216, 176], 'z')).toEqual([160, 216]);
  });
});

describe('contrast window', () => {
  it('narrows by 10 % per wheel step around its centre', () => {
    const w = scaleWindow({ lo: 0, hi: 1.1 }, 1, { lo: 0, hi: 1.1 });
    expect(w.lo).toBeCloseTo(0.05, 10);
    expect(w.hi).toBeCloseTo(1.05, 10);
  });
  it('never collapses below a thousandth of the range', () => {
    let w = { lo: 0, hi: 1 };
    for (let i = 0; i < 500; i++) w = scaleWindow(w, 1, { lo: 0, hi: 1 });
    expect(w.hi - w.lo).toBeCloseTo(0.001, 10);
  });
});

describe('group volume', () => {
  it('is voxels times the voxel in mm³, in ml', () => {
    expect(volumeMl(1000, [1, 1, 1])).toBe(1);
    expect(volumeMl(2109, [0.5, 0.5, 2])).toBeCloseTo(1.0545, 10);
    expect(volumeMl(0, [1, 2, 3])).toBe(0);
  });
});

describe('window/level drag', () => {
  it('widens across the width by the range and moves the level across the height', () => {
    const range = { lo: 0, hi: 100 };
    expect(dragWindow({ lo: 20, hi: 60 }, range, 0, 0, 200, 100)).toEqual({ lo: 20, hi: 60 });
    expect(dragWindow({ lo: 20, hi: 60 }, range, 100, 0, 200, 100)).toEqual({ lo: -5, hi: 85 });  // half the width: +50
    expect(dragWindow({ lo: 20, hi: 60 }, range, 0, -50, 200, 100)).toEqual({ lo: -30, hi: 10 });  // up half the height: level -50
    const narrow = dragWindow({ lo: 20, hi: 60 }, range, -1000, 0, 200, 100);
    expect(narrow.hi - narrow.lo).toBeCloseTo(0.1, 10);  // never narrower than a thousandth of the range
  });
});
