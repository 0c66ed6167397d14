// What an end-to-end test of the studio needs: command-line arguments, a log with checks,
// `mvtf serve` as a child process, the API, and Debian's chromium through playwright-core
// with screenshots into the --out folder.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';

export const arg = (name, fallback) => {
  const i = process.argv.indexOf(`--${name}`);
  return i > 0 ? process.argv[i + 1] : fallback;
};

const t0 = Date.now();
export const log = (m) => console.log(`[${((Date.now() - t0) / 1000).toFixed(1)} s] ${m}`);
export function check(cond, message) {
  if (!cond) throw new Error(`FAILED: ${message}`);
  log(`ok: ${message}`);
}

// A fresh --out folder with a data/ subfolder.
export function outFolder() {
  const out = path.resolve(arg('out', 'e2e-artifacts'));
  fs.rmSync(out, { recursive: true, force: true });
  fs.mkdirSync(path.join(out, 'data'), { recursive: true });
  return out;
}

// `mvtf serve ARGS --port 0`; resolves with the server process and its URL.
export async function serve(mvtf, args) {
  const server = spawn(mvtf, ['serve', ...args, '--port', '0'], { stdio: ['ignore', 'pipe', 'inherit'] });
  const url = await new Promise((resolve, reject) => {
    let text = '';
    server.stdout.on('data', (d) => {
      text += d;
      const m = text.match(/open (http:\/\/\S+)/);
      if (m) resolve(m[1]);
    });
    server.on('exit', (code) => reject(new Error(`mvtf serve exited with ${code}: ${text}`)));
    setTimeout(() => reject(new Error('mvtf serve did not print its URL')), 30000);
  });
  const api = async (p, init) => {
    const r = await fetch(new URL(p, url), init);
    const j = await r.json();
    if (!r.ok) throw new Error(`${p}: ${r.status} ${JSON.stringify(j)}`);
    return j;
  };
  return { server, url, api };
}

export async function browser(viewport = { width: 1720, height: 1000 }) {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'mvtf-e2e-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: '/usr/bin/chromium',
    headless: true,
    viewport,
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  const page = context.pages()[0] ?? (await context.newPage());
  return { context, page, close: async () => { await context.close(); fs.rmSync(profile, { recursive: true, force: true }); } };
}

// Screenshots of the page or of one element into `out`.
export function shooter(page, out) {
  return async (name, selector) => {
    const file = path.join(out, `${name}.png`);
    if (selector) await page.locator(selector).screenshot({ path: file });
    else await page.screenshot({ path: file });
    log(`screenshot ${name}.png`);
  };
}

export async function waitStatus(page, re, what, timeout = 30000) {
  await page.waitForFunction((src) => new RegExp(src).test(document.getElementById('status').textContent), re.source, { timeout })
    .catch(async () => { throw new Error(`${what}: status is "${await page.textContent('#status')}"`); });
}
