// Coalescing of requests a drag fires faster than the server answers (issue 9, "coalesce
// drags client-side"): pure, unit-tested.

// While a request is in flight, later values replace each other and only the latest goes
// out when it answers — a drag never queues up stale classifications. A failure goes to
// `failed` and resolves its submissions with undefined.
export class Coalescer<T, R> {
  private busy = false;
  private next: { value: T; waiters: Array<(r: R | undefined) => void> } | null = null;
  constructor(private send: (value: T) => Promise<R>, private failed: (e: Error) => void = () => {}) {}

  submit(value: T): Promise<R | undefined> {
    return new Promise((resolve) => {
      if (this.next) {
        // The superseded submission resolves with the answer of the one that replaces it.
        this.next.value = value;
        this.next.waiters.push(resolve);
      } else {
        this.next = { value, waiters: [resolve] };
      }
      if (!this.busy) void this.pump();
    });
  }

  private async pump(): Promise<void> {
    this.busy = true;
    while (this.next) {
      const job = this.next;
      this.next = null;
      let answer: R | undefined;
      try {
        answer = await this.send(job.value);
      } catch (e) {
        this.failed(e as Error);
      }
      for (const w of job.waiters) w(answer);
    }
    this.busy = false;
  }
}

