#!/usr/bin/env node
// Refreshes docs/viewer.png, the README's picture of the viewer: starts `stride serve` on a
// free 127.0.0.1 port, opens the page in headless Chromium, orbits the camera a little, puts
// stairs in front of the character and takes the picture while it climbs.
//
//   node tools/viewer-screenshot.mjs [--bin build/release/stride] [--model FILE]
//                                    [--out docs/viewer.png] [--high]
//
// Needs web/vendor (tools/vendor-three.sh), Debian chromium and the npm dev dependencies.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { chromium } from 'playwright-core';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const arg = (name, def) => {
    const i = process.argv.indexOf(name);
    return i > 0 ? process.argv[i + 1] : def;
};
const bin = arg('--bin', path.join(root, 'build/release/stride'));
const model = arg('--model', null);
const out = arg('--out', path.join(root, 'docs/viewer.png'));
// Shadows and antialiasing even on a software rasteriser: prettier, but a loaded machine then
// renders too slowly to keep up with the stream.
const quality = process.argv.includes('--high') ? '?quality=high' : '';

const port = await new Promise((resolve) => {
    const s = net.createServer().listen(0, '127.0.0.1', () => {
        const p = s.address().port;
        s.close(() => resolve(p));
    });
});
const args = ['serve', '--host', '127.0.0.1', '--port', String(port), '--web', path.join(root, 'web')];
if (model) args.push('--model', model);
const server = spawn(bin, args, { stdio: 'inherit' });
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const userDir = fs.mkdtempSync(path.join(os.tmpdir(), 'stride-shot-'));
let ctx = null;
try {
    for (let i = 0; ; i++) {
        try {
            if ((await fetch(`http://127.0.0.1:${port}/readyz`)).ok) break;
        } catch {
            if (i > 100) throw new Error('stride serve did not start');
        }
        await sleep(100);
    }
    ctx = await chromium.launchPersistentContext(userDir, {
        executablePath: process.env.STRIDE_CHROMIUM || '/usr/bin/chromium',
        headless: true,
        args: ['--headless=new', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
               '--disable-background-networking', '--disable-component-update', '--disable-sync'],
        viewport: { width: 1280, height: 720 },
    });
    const page = ctx.pages()[0] || (await ctx.newPage());
    // Warm up (shader compilation), then a fresh session for the picture.
    await page.goto(`http://127.0.0.1:${port}/${quality}`);
    await page.waitForFunction(() => window.__stride.frames > 60, null, { timeout: 30000 });
    await page.reload();
    await page.waitForFunction(() => window.__stride.frames > 60, null, { timeout: 30000 });
    // Orbit the camera to a three-quarter view from behind the character's right.
    await page.mouse.move(700, 500);
    await page.mouse.down();
    await page.mouse.move(610, 470, { steps: 8 });
    await page.mouse.up();
    await page.click('button[data-terrain="stairs_up"]');
    await page.waitForFunction(() => window.__stride.terrainFeatures.length === 1, null, { timeout: 10000 });
    // The flight is placed along the walking direction: keep walking and it climbs.
    const y0 = (await page.evaluate(() => window.__stride.root))[1];
    for (let i = 0; ; i++) {
        if ((await page.evaluate(() => window.__stride.root))[1] > y0 + 2 * 0.17) break;
        if (i > 400) throw new Error(`the character did not climb: ${JSON.stringify(await page.evaluate(() => window.__stride))}`);
        await sleep(100);
    }
    await page.mouse.move(1279, 719);
    fs.mkdirSync(path.dirname(out), { recursive: true });
    await page.screenshot({ path: out });
    console.log(`wrote ${path.relative(process.cwd(), out)}`);
} finally {
    if (ctx) await ctx.close();
    fs.rmSync(userDir, { recursive: true, force: true });
    server.kill('SIGTERM');
}
