// The ruler (M), as 3D Slicer's and ITK-SNAP's line measurement: a drag on a slice draws a
// line and reads its length in mm (the grid's spacing along the slice's columns and rows),
// in voxels where the data is seen in voxels (a survey's metres × milliseconds have no one
// length). The last line stays on its slice until the next one.
import * as studio from './studio';
import { pixelSize } from './view';

interface Line { axis: studio.Axis; index: number; a: studio.Pt; b: studio.Pt; text: string; }
let line: Line | null = null;

// The length of the segment a-b (slice pixels) on slices along `axis`.
export function rulerText(a: studio.Pt, b: studio.Pt, spacing: [number, number, number], geometry: 'physical' | 'index',
                          axis: studio.Axis): string {
  const [sx, sy] = pixelSize(spacing, geometry, axis);
  const d = Math.hypot((b.x - a.x) * sx, (b.y - a.y) * sy);
  return geometry === 'index' ? `${d.toFixed(1)} voxels` : `${d.toFixed(1)} mm`;
}

const ruler = studio.addStrokeTool('ruler', 'ruler: drag to measure a length on the slice (mm)', 'Ruler', 'm', (stroke) => {
  const st = studio.current();
  if (!st.dataset || stroke.length < 2) return;
  const a = stroke[0], b = stroke[stroke.length - 1];
  const text = rulerText(a, b, st.dataset.spacing, st.dataset.display.geometry, st.axis);
  line = { axis: st.axis, index: st.index, a, b, text };
  studio.status(`ruler: ${text}`);
  studio.redraw();
});

studio.addSliceOverlay((ctx, toCanvas) => {
  const st = studio.current();
  const drawn = ruler.drawn();
  const l = drawn.length > 1 ? { a: drawn[0], b: drawn[drawn.length - 1], text: st.dataset ? rulerText(drawn[0], drawn[drawn.length - 1], st.dataset.spacing, st.dataset.display.geometry, st.axis) : '' }
    : line && line.axis === st.axis && line.index === st.index ? line : null;
  if (!l) return;
  const a = toCanvas(l.a), b = toCanvas(l.b);
  ctx.save();
  ctx.strokeStyle = ctx.fillStyle = '#ffe14a';
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  ctx.moveTo(a.x, a.y);
  ctx.lineTo(b.x, b.y);
  ctx.stroke();
  for (const p of [a, b]) ctx.fillRect(p.x - 2, p.y - 2, 4, 4);
  ctx.font = 'bold 12px sans-serif';
  ctx.fillText(l.text, b.x + 6, b.y - 6);
  ctx.restore();
});

studio.on('dataset', () => { line = null; });
