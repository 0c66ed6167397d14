// The studio's HTTP API (docs/http-api.md) as typed calls. The token, when the server was
// started with one, comes from the page's ?token= and goes in a header on every request.

// nonfinite: NaN/Inf voxels, left out of min..max and shown by no TF.
export interface AttributeInfo { name: string; min: number; max: number; nonfinite: number; }
export interface DatasetInfo {
  id: string; name: string; description: string;
  dims: [number, number, number]; spacing: [number, number, number];
  attributes: AttributeInfo[]; context: string;
  // How the data's producer says it is best seen in 3D (a survey: voxels, time down).
  // axes: what a slice index means where the producer says (a survey's inline, crossline, time).
  display: { geometry: 'physical' | 'index'; z_down: boolean; axes: AxisLabel[] };
  truth: { id: number; name: string; color: string }[] | null;
  // The patient frame the file named (none for raw, SEG-Y, netCDF, synthetic data) and how
  // each slice axis is shown in either convention (core/orientation.hpp).
  frame: 'LPS' | 'RAS' | null;
  orientation: Record<Convention, Record<'x' | 'y' | 'z', SliceOrientation>>;
}
export type Convention = 'radiological' | 'neurological';
// Index i along the axis is first + i * step (core/dataset.hpp); an empty name: plain x, y, z.
export interface AxisLabel { name: string; first: number; step: number; unit: string; }
export interface SliceOrientation {
  transpose: boolean; flip_x: boolean; flip_y: boolean; plane: string;
  letters: { left: string; right: string; top: string; bottom: string };
}
// prompts: GuideME extracted it and corrective prompts refine it (docs/http-api.md).
export interface Group { id: number; name: string; color: string; visible: boolean; voxels: number; feature?: string | null; prompts?: boolean; }
export interface Groups {
  groups: Group[]; version: number; can_undo: boolean; can_redo: boolean; undo: string; redo: string;
  removed?: number;
}
// Which other groups' voxels a feature may take (the Groups panel's select).
export type Overwrite = 'none' | 'visible' | 'all';
export const overwrite = (): Overwrite => (document.getElementById('overwrite') as HTMLSelectElement | null)?.value as Overwrite ?? 'none';
export interface ExtractResult {
  label: number; name: string; voxels: number; kept_by_others: number; iterations: number; R: number; elapsed_ms: number;
  times_ms: Record<string, number>; lasso: [number, number][];
  method: 'evidence' | 'reference'; warnings: string[];  // what the user must be told before trusting it
}

export class ApiError extends Error {
  constructor(public status: number, message: string, public field: string) { super(message); }
}

const token = new URLSearchParams(location.search).get('token');

// X-Mvtf-Request on every request: the server refuses a changing request that has neither
// it nor a JSON body (a cross-site form cannot send either; docs/http-api.md, Security).
function headers(json: boolean): Record<string, string> {
  const h: Record<string, string> = { 'X-Mvtf-Request': '1' };
  if (token) h['X-Mvtf-Token'] = token;
  if (json) h['Content-Type'] = 'application/json';
  return h;
}

async function check(r: Response): Promise<Response> {
  if (r.ok) return r;
  let message = `${r.status} ${r.statusText}`, field = '';
  try {
    const j = await r.json();
    message = j.error?.message ?? message;
    field = j.error?.field ?? '';
  } catch { /* not JSON: keep the status line */ }
  throw new ApiError(r.status, message, field);
}

export async function getJson<T>(path: string, signal?: AbortSignal): Promise<T> {
  return (await check(await fetch(path, { headers: headers(false), signal }))).json();
}

export async function sendJson<T>(method: string, path: string, body?: unknown): Promise<T> {
  const r = await fetch(path, { method, headers: headers(body !== undefined), body: body === undefined ? undefined : JSON.stringify(body) });
  return (await check(r)).json();
}

export async function getBitmap(path: string, signal?: AbortSignal): Promise<{ bitmap: ImageBitmap; response: Response }> {
  const r = await check(await fetch(path, { headers: headers(false), signal }));
  return { bitmap: await createImageBitmap(await r.blob()), response: r };
}

export function query(params: Record<string, string | number | boolean>): string {
  return Object.entries(params).map(([k, v]) => `${encodeURIComponent(k)}=${encodeURIComponent(String(v))}`).join('&');
}

export const ds = (id: string) => `/api/datasets/${encodeURIComponent(id)}`;
