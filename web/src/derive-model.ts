// What the derive tab (derive.ts) sends and reads: the server's job JSON (docs/http-api.md,
// "Derived attributes") and the spec text of attributes/derive.hpp. No DOM, so vitest
// covers it.

export interface DeriveJob {
  id: string; dataset: string; spec: string; source: string; attributes: string[];
  state: 'queued' | 'running' | 'done' | 'failed' | 'cancelled';
  stage: string; progress: number; elapsed_ms: number; error?: string;
}

// The parameters each kind takes, with the kernels' defaults (attributes/derive.hpp).
export const KINDS: Record<string, string> = {
  gradmag: '',
  occlusion: 'R=40,eta=0.005',
  stats: 'rmax=8,conf=0.1,normality=0.999',
  size: 'min=2,max=32,levels=4,contrast=0.05,polarity=both',
  instantaneous: '',
  semblance: 'traces=1,samples=4',
  phase_entropy: 'bins=16,traces=2,samples=1',
};

// "kind" + "k=v,..." -> the spec the server parses ("stats:conf=0.1").
export function specOf(kind: string, params: string): string {
  const p = params.replace(/\s+/g, '');
  return p ? `${kind}:${p}` : kind;
}

// "a, b" -> ["a", "b"]; empty -> [] (the spec's own names).
export function namesOf(text: string): string[] {
  return text.split(',').map((s) => s.trim()).filter((s) => s.length > 0);
}

export const finished = (j: DeriveJob) => j.state === 'done' || j.state === 'failed' || j.state === 'cancelled';
