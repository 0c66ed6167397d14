import { describe, expect, it } from 'vitest';
import {
  canvasToImage, canvasToPixel, dragWindow, imageMatrix, imageToCanvas, panBy, pixelToCanvas, scaleWindow, screenShape, sliceShape,
  volumeMl, zoomAt, ctPresets, looksLikeHounsfield, presetWindow, sliceLabel, autoExaggeration,
} from '../src/view';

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
  it('mirrors a slice whose rows run up, so superior is at the top', () => {
    const up = { ...v, orient: { transpose: false, flip_x: false, flip_y: true } };
    // Row 0 (inferior) is drawn at the bottom: image y 0 -> canvas 225, y 100 -> 75.
    expect(imageToCanvas(up, 300, 300, { x: 0, y: 0 })).toEqual({ x: 0, y: 225 });
    expect(canvasToPixel(up, 300, 300, { x: 1, y: 224 })).toEqual({ x: 0, y: 0 });
    expect(canvasToPixel(up, 300, 300, { x: 1, y: 76 })).toEqual({ x: 0, y: 99 });
  });
  it('transposes, then mirrors, and maps back', () => {
    const t = { ...v, orient: { transpose: true, flip_x: true, flip_y: false } };
    expect(screenShape(t)).toEqual([100, 200]);
    // 100 x 200 on screen in 300 x 300: scale 1.5, x spans 75..225. Image (x, y) -> screen (100 - y, x).
    expect(imageToCanvas(t, 300, 300, { x: 0, y: 0 })).toEqual({ x: 225, y: 0 });
    expect(imageToCanvas(t, 300, 300, { x: 200, y: 100 })).toEqual({ x: 75, y: 300 });
    for (const px of [{ x: 0, y: 0 }, { x: 17, y: 63 }, { x: 199, y: 99 }])
      expect(canvasToPixel(t, 300, 300, pixelToCanvas(t, 300, 300, px))).toEqual(px);
    // The canvas matrix puts the image's corners where the points go.
    const [a, b, c, d, e, f] = imageMatrix(t, 300, 300);
    const at = (x: number, y: number) => ({ x: a * x + c * y + e, y: b * x + d * y + f });
    expect(at(200, 100)).toEqual(imageToCanvas(t, 300, 300, { x: 200, y: 100 }));
    expect(at(0, 100)).toEqual(imageToCanvas(t, 300, 300, { x: 0, y: 100 }));
  });
  it('keeps the proportions of an anisotropic grid', () => {
    // 200 x 100 pixels of 1 x 3 mm: 200 x 300 mm, fitted into 300 x 300 at 1 px per mm.
    const mm = { ...v, center: { x: 100, y: 50 }, pixel: [1, 3] as [number, number], orient: { transpose: true, flip_x: false, flip_y: true } };
    expect(screenShape(mm)).toEqual([300, 200]);
    expect(imageToCanvas(mm, 300, 300, { x: 0, y: 0 })).toEqual({ x: 0, y: 250 });
    expect(imageToCanvas(mm, 300, 300, { x: 200, y: 100 })).toEqual({ x: 300, y: 50 });
    for (const px of [{ x: 0, y: 0 }, { x: 17, y: 63 }, { x: 199, y: 99 }])
      expect(canvasToPixel(mm, 300, 300, pixelToCanvas(mm, 300, 300, px))).toEqual(px);
  });
  it('pans with the hand on a mirrored slice', () => {
    const m = { ...v, orient: { transpose: false, flip_x: true, flip_y: true } };
    const from = { x: 100, y: 100 }, to = { x: 130, y: 70 };
    const grabbed = canvasToImage(m, 300, 300, from);
    const after = canvasToImage(panBy(m, 300, 300, from, to), 300, 300, to);
    expect(after.x).toBeCloseTo(grabbed.x, 10);
    expect(after.y).toBeCloseTo(grabbed.y, 10);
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

describe('CT window presets', () => {
  it('turns width / level into the window radiology means by it', () => {
    expect(presetWindow(ctPresets.find((p) => p.name === 'brain')!)).toEqual({ lo: 0, hi: 80 });
    expect(presetWindow(ctPresets.find((p) => p.name === 'lung')!)).toEqual({ lo: -1350, hi: 150 });
  });
  it('offers them for Hounsfield units only', () => {
    expect(looksLikeHounsfield({ lo: -1024, hi: 2986 })).toBe(true);
    expect(looksLikeHounsfield({ lo: 0, hi: 4095 })).toBe(false);  // an MR scanner's counts
    expect(looksLikeHounsfield({ lo: -3.2, hi: 5.1 })).toBe(false);  // z-scored MR
  });
});

describe('survey numbering', () => {
  it('names slices by line number and time', () => {
    expect(sliceLabel({ name: 'inline', first: 111, step: 1, unit: '' }, 11)).toBe('inline 122');
    expect(sliceLabel({ name: 'time', first: 4, step: 4, unit: 'ms' }, 10)).toBe('time 44 ms');
    expect(sliceLabel({ name: 'time', first: 0, step: 0.1, unit: 'ms' }, 3)).toBe('time 0.3 ms');
    expect(sliceLabel({ name: '', first: 0, step: 1, unit: '' }, 3)).toBe('');
  });
  it('exaggerates a thin crop so its vertical slices are not strips', () => {
    expect(autoExaggeration([23, 18, 75])).toBe(0.27);
    expect(autoExaggeration([128, 128, 128])).toBe(1);
    expect(autoExaggeration([400, 400, 4])).toBe(10);
  });
});
