// The client context the parameter-space editors share (issue 9): the open dataset and
// slice, the groups, `putFeature` (TF features, docs/http-api.md "TF features") with drag
// coalescing, the refresh after an edit (overlays, PCP, 3D view), slice tools and overlays
// that editors add to the slice panels, and the tabbed parameter-space area. main.ts
// connects it to its state; editors (hdtf.ts, projection.ts, combined.ts, …) import it.

import { Convention, DatasetInfo, Groups, SliceOrientation, ds, sendJson } from './api';
import { Coalescer } from './coalesce';
import { SliceView, clamp, imageToCanvas } from './view';

export { Coalescer };

export type Axis = 'x' | 'y' | 'z';

export interface StudioState {
  dataset: DatasetInfo | null;
  axis: Axis;
  index: number;
  groups: Groups | null;
  selected: number;  // the selected group in the group manager
  view3d: { azimuth: number; elevation: number; zoom: number; width: number; height: number;
            geometry: 'physical' | 'index'; exaggerate_z: number; z_down: boolean };
  lasso3d: { x: number; y: number }[];  // the polygon drawn on the 3D view (Shift+drag)
}

export interface FeatureAnswer extends Groups {
  feature: string;
  voxels: Record<string, number>;
  times_ms: { classify: number; merge: number; total: number };
}

// What main.ts provides.
export interface StudioHost {
  state(): StudioState;
  refresh(g?: Groups): Promise<void>;  // groups, overlays, 3D view
  redraw(): void;                      // the slice panels
  reloadDataset?(): Promise<void>;     // re-reads the dataset (derived attributes joined), emits 'dataset'
  status(text: string, kind?: 'info' | 'busy' | 'error'): void;
  closedLasso?(): Pt[] | null;         // the slice lasso's outline (pixels) when it is closed
  clearLasso?(): void;
  setIndex?(index: number): void;      // the multipanel's slice along its axis
  // The panel of `attribute`: its window and colour map; and the display convention.
  sliceLook?(attribute: string): { lo: number; hi: number; colormap: string };
  convention?(): Convention;
}

// 'features': the server's TF features changed under the editors (undo, redo, a session
// load), so an editor holding one reads it back. 'view': the display convention or a window.
type Event = 'dataset' | 'slice' | 'groups' | 'features' | 'view';
const listeners: Record<Event, Array<() => void>> = { dataset: [], slice: [], groups: [], features: [], view: [] };
let host: StudioHost | null = null;

export function connect(h: StudioHost): void { host = h; }
export function current(): StudioState {
  if (!host) throw new Error('studio not connected');
  return host.state();
}
export function on(event: Event, f: () => void): void { listeners[event].push(f); }
export function emit(event: Event): void { for (const f of listeners[event]) f(); }
export function status(text: string, kind: 'info' | 'busy' | 'error' = 'info'): void { host?.status(text, kind); }
export function redraw(): void { host?.redraw(); }
export async function refresh(g?: Groups): Promise<void> { await host?.refresh(g); }
export async function reloadDataset(): Promise<void> { await host?.reloadDataset?.(); }
export function datasetPath(): string { return ds(current().dataset!.id); }
export function closedLasso(): Pt[] | null { return host?.closedLasso?.() ?? null; }
export function setIndex(index: number): void { host?.setIndex?.(index); }
export function convention(): Convention { return host?.convention?.() ?? 'radiological'; }
export function sliceLook(attribute: string): { lo: number; hi: number; colormap: string } {
  const a = current().dataset!.attributes.find((x) => x.name === attribute)!;
  return host?.sliceLook?.(attribute) ?? { lo: a.min, hi: a.max, colormap: 'gray' };
}
// How slices along `axis` are shown (core/orientation.hpp) in the current convention.
export function orientation(axis: Axis): SliceOrientation { return current().dataset!.orientation[convention()][axis]; }
export function clearLasso(): void { host?.clearLasso?.(); }

// ---------------------------------------------------------------- coalesced feature PUTs

const coalescers = new Map<string, Coalescer<unknown, FeatureAnswer>>();

// PUT /features/{fid} with the latest TF, then the linked refresh (slices, PCP, 3D).
export async function putFeature(fid: string, tf: unknown): Promise<FeatureAnswer | undefined> {
  const key = `${current().dataset!.id}/${fid}`;
  let c = coalescers.get(key);
  if (!c) {
    c = new Coalescer<unknown, FeatureAnswer>(async (t) => {
      const a = await sendJson<FeatureAnswer>('PUT', `${datasetPath()}/features/${encodeURIComponent(fid)}`, { tf: t });
      await refresh(a);
      return a;
    }, (e) => status(`feature ${fid} failed: ${e.message}`, 'error'));
    coalescers.set(key, c);
  }
  return c.submit(tf);
}

export async function deleteFeature(fid: string): Promise<void> {
  await refresh(await sendJson<Groups>('DELETE', `${datasetPath()}/features/${encodeURIComponent(fid)}`));
}

// ---------------------------------------------------------------- slice tools and overlays

export interface Pt { x: number; y: number; }
// A tool on the slice panels: image coordinates (continuous, pixel (x, y) covers
// [x, x+1) × [y, y+1)).
export interface SliceTool {
  title: string;
  down(p: Pt): void;
  move(p: Pt): void;
  up(p: Pt): void;
}
// Drawn over every panel; `toCanvas` maps image to canvas coordinates, `put` draws an image in
// the slice's layout (one pixel a voxel) oriented as the panel shows the slice.
export type SliceOverlay = (ctx: CanvasRenderingContext2D, toCanvas: (p: Pt) => Pt, scale: number,
  put: (img: CanvasImageSource, alpha: number) => void) => void;

export const sliceTools = new Map<string, SliceTool>();
export const sliceOverlays: SliceOverlay[] = [];
// Shortcut key (lower case) -> tool name, for the tools that have one; and keys editors
// add for their own actions. main.ts reads both in its one key handler.
export const toolKeys = new Map<string, string>();
export const keyActions = new Map<string, () => void>();
export function addKey(key: string, action: () => void): void { keyActions.set(key.toLowerCase(), action); }
// Also adds its button to the toolbar's tool group (main.ts wires the buttons); `key` is its
// shortcut, shown in the button's title.
export function addSliceTool(name: string, tool: SliceTool, label: string, key?: string): void {
  sliceTools.set(name, tool);
  if (key) toolKeys.set(key.toLowerCase(), name);
  const b = document.createElement('button');
  b.dataset.tool = name;
  b.textContent = label;
  b.title = key ? `${tool.title} (${key.toUpperCase()})` : tool.title;
  document.getElementById('tools')?.append(b);
}
export function addSliceOverlay(o: SliceOverlay): void { sliceOverlays.push(o); }

// A slice tool that records one drag (image coordinates) and hands it to `done` on release:
// the lassos and brushes of the editors. `drawn()` is the drag in progress, for an overlay.
export function addStrokeTool(name: string, title: string, label: string, key: string,
                              done: (points: Pt[]) => void): { drawn(): Pt[] } {
  let stroke: Pt[] = [];
  addSliceTool(name, {
    title,
    down: (p) => { stroke = [p]; },
    move: (p) => { stroke.push(p); redraw(); },
    up: () => {
      const points = stroke;
      stroke = [];
      redraw();
      done(points);
    },
  }, label, key);
  return { drawn: () => stroke };
}

// The polyline through `points` (image coordinates) as a path on `ctx`, for the caller to stroke.
export function tracePath(ctx: CanvasRenderingContext2D, toCanvas: (p: Pt) => Pt, points: Pt[]): void {
  ctx.beginPath();
  points.forEach((p, i) => { const c = toCanvas(p); if (i) ctx.lineTo(c.x, c.y); else ctx.moveTo(c.x, c.y); });
}

// The patient directions at a slice panel's edges (core/orientation.hpp), as Slicer and
// ITK-SNAP print them: just outside the image where the panel has room, else just inside
// its edge; nothing for data in no patient frame.
export function drawLetters(ctx: CanvasRenderingContext2D, v: SliceView, W: number, H: number,
                            l: { left: string; right: string; top: string; bottom: string }): void {
  if (!l.left) return;
  const a = imageToCanvas(v, W, H, { x: 0, y: 0 }), b = imageToCanvas(v, W, H, { x: v.width, y: v.height });
  const x0 = clamp(Math.min(a.x, b.x) - 4, 4, W / 2), x1 = clamp(Math.max(a.x, b.x) + 4, W / 2, W - 4);
  const y0 = clamp(Math.min(a.y, b.y) - 2, 4, H / 2), y1 = clamp(Math.max(a.y, b.y) + 2, H / 2, H - 4);
  ctx.save();
  ctx.font = 'bold 13px sans-serif';
  ctx.fillStyle = '#ffd24a';
  ctx.textBaseline = 'middle';
  ctx.textAlign = x0 > 4 ? 'right' : 'left'; ctx.fillText(l.left, x0, H / 2);
  ctx.textAlign = x1 < W - 4 ? 'left' : 'right'; ctx.fillText(l.right, x1, H / 2);
  ctx.textAlign = 'center';
  ctx.textBaseline = y0 > 4 ? 'bottom' : 'top'; ctx.fillText(l.top, W / 2, y0);
  ctx.textBaseline = y1 < H - 4 ? 'top' : 'bottom'; ctx.fillText(l.bottom, W / 2, y1);
  ctx.restore();
}

// A click tool on the 3D view (canvas pixels of the frame).
export interface ViewTool { title: string; click(p: Pt): void; }
export const viewTools = new Map<string, ViewTool>();
export const viewTool = { name: '' };  // the active one ('' = orbit only)
export function addViewTool(name: string, t: ViewTool): void { viewTools.set(name, t); }

// ---------------------------------------------------------------- parameter-space tabs

// Adds a tab to the parameter-space area; `shown` runs whenever it becomes visible.
export function addParamTab(name: string, element: HTMLElement, shown?: () => void): void {
  const tabs = document.getElementById('param-tabs')!;
  const body = document.getElementById('param-body')!;
  const button = document.createElement('button');
  button.textContent = name;
  button.dataset.tab = name;
  element.classList.add('param-pane');
  element.dataset.tab = name;
  const show = () => {
    tabs.querySelectorAll('button').forEach((b) => b.classList.toggle('on', b === button));
    body.querySelectorAll<HTMLElement>('.param-pane').forEach((p) => { p.hidden = p !== element; });
    shown?.();
  };
  button.onclick = show;
  tabs.append(button);
  body.append(element);
  if (tabs.children.length === 1) show(); else element.hidden = true;
}
