// server_many.test.mjs - 60 sessions at once, each its own character: each is steered to its
// own heading, and each keeps 36 FPS with no gaps in its sequence.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, connect, seqGaps, wrapPi, sleep, httpGet } from './lib/stride.mjs';

const N = 60;

test(`${N} concurrent sessions each get their own character`, async () => {
  const srv = await startServer(['--max-per-ip', String(N + 5)]);
  try {
    const cs = await Promise.all(Array.from({ length: N }, () => connect(srv.url)));
    assert.equal(new Set(cs.map((c) => c.hello.session)).size, N, 'distinct session ids');
    // Everyone starts at the origin facing +Z; steer client i to its own heading.
    const want = cs.map((_, i) => wrapPi(-2.6 + (5.2 * i) / (N - 1)));
    cs.forEach((c, i) => c.send({ type: 'control', seq: 1, heading: want[i] }));
    const starts = cs.map((c) => c.frames.length);
    await sleep(5000);
    const m = await httpGet(srv.http + '/metrics');
    assert.equal(Number(m.body.match(/^stride_sessions (\d+)$/m)[1]), N);
    for (let i = 0; i < N; i++) {
      const c = cs[i];
      const fr = c.frames.slice(starts[i]);
      const rate = (fr.length - 1) / ((fr[fr.length - 1].at - fr[0].at) / 1000);
      assert.ok(rate >= 35.5, `client ${i}: ${rate.toFixed(2)} FPS`);
      // No gaps once the connection storm is over: while 60 handshakes are served at once the
      // first frames of the earliest sessions may be replaced (latest wins), by design.
      assert.deepEqual(seqGaps(c.frames.filter((f) => f.seq >= 18)), [], `client ${i}: seq gaps`);
      const last = c.lastFrame();
      assert.ok(Math.abs(wrapPi(last.q[3] - want[i])) < 0.2, `client ${i}: heading ${last.q[3].toFixed(2)} want ${want[i].toFixed(2)}`);
    }
    // Different headings make different characters: final root positions are all distinct.
    const pos = cs.map((c) => [c.lastFrame().q[0], c.lastFrame().q[2]]);
    for (let i = 0; i < N; i++) for (let j = i + 1; j < N; j++) assert.ok(Math.hypot(pos[i][0] - pos[j][0], pos[i][1] - pos[j][1]) > 0.01, `clients ${i} and ${j} share a character`);
    await Promise.all(cs.map((c) => c.close()));
  } finally {
    const r = await srv.stop();
    assert.equal(r.code, 0);
  }
});
