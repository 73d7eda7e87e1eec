// Whole-process faults against a real `stride serve` on 127.0.0.1: a connection storm (memory
// and descriptors must come back) and SIGTERM under load (every client gets a close frame, the
// process exits 0 within a second).
import test from 'node:test';
import assert from 'node:assert/strict';
import { startServer, connectPose, PoseClient, sleep, until, fmt, nowMs, procStatus, perfOk } from './lib/faults.mjs';

// total connect/close cycles over `lanes` concurrent connections. Every third closes cleanly
// right after hello, every third after its first frame, every third vanishes with a TCP reset.
async function storm(url, total, lanes) {
  let next = 0;
  async function lane() {
    while (next < total) {
      const i = next++;
      const c = await connectPose(url);
      if (i % 3 === 1) await until(() => c.frames >= 1, 5000, 'a frame');
      if (i % 3 === 2) await c.reset();
      else await c.close();
    }
  }
  await Promise.all(Array.from({ length: lanes }, lane));
}

test('a storm of 1000 connect/close cycles: memory and descriptors return to baseline', async () => {
  const srv = await startServer([]);
  try {
    const zero = () => until(async () => (await srv.metrics()).get('stride_sessions') === 0, 5000, 'no sessions left');
    const rssStart = srv.rssKb();
    // Warm-up at the same concurrency: allocator arenas and lws tables reach their working size.
    await storm(srv.url, 200, 20);
    await zero();
    await sleep(300);
    const base = srv.rssKb(), fds0 = srv.fds();
    let peak = base;
    const sampler = setInterval(() => { peak = Math.max(peak, srv.rssKb()); }, 50);
    const t0 = nowMs();
    await storm(srv.url, 1000, 20);
    const ms = nowMs() - t0;
    clearInterval(sampler);
    await zero();
    await sleep(300);
    const after = srv.rssKb();
    const m = await srv.metrics();
    console.log(`# storm: 1000 cycles in ${fmt(ms / 1000, 2)} s (${fmt(1000 / (ms / 1000), 0)}/s, 20 at once); RSS start ${rssStart} kB, ` +
      `baseline ${base} kB, peak ${peak} kB, after ${after} kB (${after >= base ? '+' : ''}${after - base} kB, ` +
      `${fmt((100 * (after - base)) / base, 1)} %); fds ${fds0} -> ${srv.fds()}; HWM ${procStatus(srv.pid).VmHWM} kB`);
    assert.equal(m.get('stride_sessions_started_total'), 1200);
    assert.equal(m.get('stride_sessions_closed_total{reason="client"}'), 1200);
    assert.equal(srv.fds(), fds0, 'descriptors leaked');
    perfOk(after - base < Math.max(1024, 0.1 * base), `RSS grew by ${after - base} kB over 1000 sessions`);
    // And it still serves.
    const c = await connectPose(srv.url);
    await until(() => c.frames >= 10, 3000, 'frames after the storm');
    await c.close();
  } finally {
    const r = await srv.stop();
    assert.equal(r.code, 0, `server exit ${JSON.stringify(r)}: ${srv.stderr()}`);
  }
});

test('SIGTERM under load: every client gets bye and close 1001, exit 0 within a second', async () => {
  const srv = await startServer(['--drain-ms', '800', '--verbose']);
  let exited = false;
  try {
    const clients = await Promise.all(Array.from({ length: 60 }, () => connectPose(srv.url)));
    // Two of them have stopped reading: their close frame waits in the socket buffers.
    const stalled = clients.slice(0, 2);
    for (const c of stalled) c.ws._socket.pause();
    // Load: steering and terrain changes from everyone, continuously.
    let k = 0;
    const steer = setInterval(() => {
      for (const c of clients.slice(2)) {
        if (k % 10 === 0) c.send({ type: 'terrain', op: 'set', features: [{ kind: 'box', x: 0, z: 2, heading: 0, sx: 1, sz: 1, height: 0.1 }] });
        else c.send({ type: 'control', dir: [Math.cos(k), Math.sin(k)] });
      }
      k++;
    }, 100);
    await sleep(1500);
    assert.ok(clients.slice(2).every((c) => c.frames > 30 && !c.closed));
    // New connections keep arriving while the signal lands.
    const late = Array.from({ length: 10 }, () => new PoseClient(srv.url));
    for (const c of late) c.opened.catch(() => {}); // refused or cut: fine, as long as it ends
    const t0 = nowMs(), tKill = performance.now();
    srv.proc.kill('SIGTERM');
    const r = await srv.exited;
    exited = true;
    const exitMs = r.at - tKill;
    clearInterval(steer);
    for (const c of stalled) c.ws._socket.resume();
    await Promise.race([Promise.all(clients.map((c) => c.closedP)), sleep(3000)]);
    await Promise.race([Promise.all(late.map((c) => c.closedP)), sleep(3000)]);
    const codes = {};
    for (const c of clients) codes[c.closed?.code] = (codes[c.closed?.code] || 0) + 1;
    const lastClose = Math.max(...clients.map((c) => c.closed?.at ?? Infinity)) - t0;
    console.log(`# SIGTERM with 60 sessions (2 stalled) + 10 connecting: exit ${r.code} after ${fmt(exitMs, 0)} ms; ` +
      `close codes ${JSON.stringify(codes)}; last close frame ${fmt(lastClose, 0)} ms after the signal; ` +
      `late clients: ${late.map((c) => c.closed?.code ?? 'open').join(',')}`);
    assert.equal(r.code, 0, srv.stderr());
    assert.equal(r.signal, null);
    perfOk(exitMs < 1000, `exit took ${fmt(exitMs, 0)} ms`);
    const odd = clients.filter((c) => c.closed?.code !== 1001);
    const why = odd.map((c) => `close ${c.closed?.code} after ${c.frames} frames, bye ${JSON.stringify(c.byType('bye').map((b) => b.reason))}, session ${c.hello?.session}`);
    const log = srv.stderr().split('\n').filter((l) => odd.some((c) => l.includes(c.hello?.session))).join('\n');
    for (const c of clients) {
      assert.equal(c.closed?.code, 1001, `a client saw close ${c.closed?.code}: ${why.join('; ')}\n${log}`);
      assert.deepEqual(c.byType('bye').map((b) => [b.reason, b.code]), [['shutdown', 1001]]);
    }
    // Connections that raced the signal either were told (1001) or never opened; none hang.
    for (const c of late) assert.ok(c.closed, 'a connection racing the signal was left open');
  } finally {
    if (!exited) await srv.stop('SIGKILL');
  }
});
