// Hostile bytes on the wire against a real `stride serve` on 127.0.0.1: oversize messages,
// hand-built invalid WebSocket frames (RFC 6455 sections 5 and 7) over raw node:net sockets,
// refused handshakes, and slow HTTP headers (slowloris). Each expected result is what
// libwebsockets 4.1.6 plus the daemon do; the deviations from the RFC that lws 4.1.6 has are
// recorded as such (KNOWN DEVIATION) so that a library upgrade that fixes them shows up here.
// Throughout, observer clients in a worker thread must keep streaming untouched.
import test from 'node:test';
import assert from 'node:assert/strict';
import {
  startServer, connectPose, rawConnect, RawWs, OP, wsFrame, sleep, until, fmt, nowMs,
  Observers, frameTiming, httpStatus, perfOk,
} from './lib/faults.mjs';

const PERIOD_MS = 1000 / 36;
const CLOSE_OK = Buffer.from([0x03, 0xe8]); // 1000

async function withServer(args, fn) {
  const srv = await startServer(args);
  const obs = new Observers(srv.url, 4);
  try {
    await obs.ready;
    const t0 = nowMs();
    await fn(srv);
    await sleep(Math.max(0, t0 + 1000 - nowMs())); // a window long enough to judge
    const t1 = nowMs();
    const s = frameTiming((await obs.collect()).clients, t0, t1, PERIOD_MS);
    console.log(`# observers: ${s.n} gaps, p50 ${fmt(s.p50)} ms, p99 ${fmt(s.p99)} ms, max ${fmt(s.max)} ms, seq discontinuities ${s.seqGaps}`);
    perfOk(s.max < 500 && s.seqGaps <= 0.03 * s.n, 'observers were disturbed');
    const closed = (await obs.collect()).clients.filter((c) => c.closed).map((c) => `${c.closed.code} ${c.closed.reason}`);
    assert.deepEqual(closed, [], 'an observer was closed');
    assert.equal(await httpStatus(`${srv.http}/healthz`), 200);
    await obs.close();
  } finally {
    await obs.worker.terminate();
    const r = await srv.stop();
    assert.equal(r.code, 0, `server exit ${JSON.stringify(r)}: ${srv.stderr()}`);
  }
}

// Opens a raw session, runs send(r), then waits for a close frame or the end of the TCP
// connection. Returns what happened.
async function probe(port, send, { waitMs = 3000 } = {}) {
  const r = await rawConnect(port);
  await send(r);
  await until(() => r.closeCode !== null || r.ended, waitMs, 'a close frame or the end of the connection').catch(() => {});
  const out = { close: r.closeCode, ended: r.ended, texts: r.texts.filter((m) => m.type !== 'hello' && m.type !== 'state'), pongs: r.pongs };
  r.destroy();
  return out;
}

// Sends a valid message, then a clean close; the session must still have been working.
async function afterwards(r, msg = { type: 'ping', seq: 99 }) {
  r.text(JSON.stringify(msg));
  await until(() => r.json('pong').some((p) => p.seq === msg.seq), 2000, 'a pong: the session still works').catch(() => {});
  r.send({ opcode: OP.CLOSE, payload: CLOSE_OK });
}

test('invalid WebSocket frames fail the connection as RFC 6455 says (lws 4.1.6 deviations recorded)', async () => {
  await withServer([], async (srv) => {
    const p = (send, o) => probe(srv.port, send, o);
    const cases = [
      ['reserved opcode 3', (r) => r.send({ opcode: 3, payload: 'x' }), 1002],
      ['reserved control opcode 11', (r) => r.send({ opcode: 11, payload: 'x' }), 1002],
      ['RSV1 without an extension', (r) => r.send({ opcode: OP.TEXT, rsv: 4, payload: '{"type":"ping"}' }), 1002],
      ['RSV2|RSV3', (r) => r.send({ opcode: OP.TEXT, rsv: 3, payload: '{"type":"ping"}' }), 1002],
      ['fragmented ping', (r) => { r.send({ opcode: OP.PING, fin: false, payload: 'a' }); r.send({ opcode: OP.CONT, payload: 'b' }); }, 1002],
      ['continuation with nothing to continue', (r) => r.send({ opcode: OP.CONT, payload: 'x' }), 1002],
      ['new text frame inside a fragmented message', (r) => { r.send({ opcode: OP.TEXT, fin: false, payload: '{"type":' }); r.send({ opcode: OP.TEXT, payload: '"ping"}' }); }, 1002],
      ['close code 999 (invalid)', (r) => r.send({ opcode: OP.CLOSE, payload: Buffer.from([0x03, 0xe7]) }), 1002],
      ['close code 1005 (never on the wire)', (r) => r.send({ opcode: OP.CLOSE, payload: Buffer.from([0x03, 0xed]) }), 1002],
      ['client close 1000', (r) => r.send({ opcode: OP.CLOSE, payload: CLOSE_OK }), 1000],
    ];
    for (const [name, send, want] of cases) {
      const got = await p(send);
      assert.equal(got.close, want, `${name}: close ${got.close} (ended: ${got.ended})`);
      console.log(`# ${name}: close ${got.close}`);
    }

    // Control frames carry at most 125 bytes: 125 is answered with the same payload, 126 makes
    // lws drop the connection at once (no close frame).
    let got = await p(async (r) => {
      r.send({ opcode: OP.PING, payload: Buffer.alloc(125, 0x61) });
      await until(() => r.pongs.length, 2000, 'pong');
      r.send({ opcode: OP.CLOSE, payload: CLOSE_OK });
    });
    assert.equal(got.pongs.length, 1);
    assert.ok(got.pongs[0].equals(Buffer.alloc(125, 0x61)));
    got = await p((r) => r.send({ opcode: OP.PING, payload: Buffer.alloc(126, 0x61) }));
    assert.equal(got.close, null);
    assert.ok(got.ended, 'a 126-byte ping did not end the connection');

    // A ping between the fragments of a message is answered, and the message still arrives.
    got = await p(async (r) => {
      r.send({ opcode: OP.TEXT, fin: false, payload: '{"type":"pi' });
      r.send({ opcode: OP.PING, payload: 'mid' });
      r.send({ opcode: OP.CONT, payload: 'ng","seq":5}' });
      await until(() => r.json('pong').length, 2000, 'app pong');
      r.send({ opcode: OP.CLOSE, payload: CLOSE_OK });
    });
    assert.deepEqual(got.pongs.map(String), ['mid']);
    assert.deepEqual(got.texts.filter((m) => m.type === 'pong').map((m) => m.seq), [5]);

    // Invalid UTF-8 in a text message: the daemon's decoder answers bad_utf8 (it validates
    // itself; lws's VALIDATE_UTF8 is off) and the session goes on.
    got = await p(async (r) => {
      r.send({ opcode: OP.TEXT, payload: Buffer.from([0x7b, 0x22, 0xc0, 0xaf, 0x22, 0x7d]) });
      r.send({ opcode: OP.TEXT, payload: Buffer.from([0x7b, 0x22, 0xed, 0xa0, 0x80, 0x22, 0x7d]) }); // a surrogate
      await until(() => r.json('error').length >= 2, 2000, 'two errors');
      await afterwards(r);
    });
    assert.deepEqual(got.texts.filter((m) => m.type === 'error').map((m) => [m.code, m.fatal]), [['bad_utf8', false], ['bad_utf8', false]]);
    assert.ok(got.texts.some((m) => m.type === 'pong' && m.seq === 99));
    assert.equal(got.close, 1000);

    // Binary messages are refused with an error; the session goes on.
    got = await p(async (r) => {
      r.send({ opcode: OP.BINARY, payload: Buffer.from('{"type":"ping"}') });
      await until(() => r.json('error').length, 2000, 'error');
      await afterwards(r);
    });
    assert.deepEqual(got.texts.filter((m) => m.type === 'error').map((m) => m.code), ['binary_message']);
    assert.ok(got.texts.some((m) => m.type === 'pong' && m.seq === 99));

    // KNOWN DEVIATION (lws 4.1.6, fixed upstream in v5.0.0): an unmasked client frame must
    // fail the connection (RFC 6455 5.1) but is delivered to the application.
    got = await p(async (r) => {
      r.send({ opcode: OP.TEXT, payload: '{"type":"ping","seq":7}', mask: null });
      await until(() => r.json('pong').length, 2000, 'pong to the unmasked ping').catch(() => {});
      r.send({ opcode: OP.CLOSE, payload: CLOSE_OK });
    });
    assert.deepEqual(got.texts.filter((m) => m.type === 'pong').map((m) => m.seq), [7], 'unmasked frame: lws behaviour changed, update the test and PROTOCOL.md');
    console.log('# KNOWN DEVIATION: unmasked client frames are accepted (lws 4.1.6)');

    // KNOWN DEVIATION (lws 4.1.6): a close frame with a 1-byte payload, or a close reason that
    // is not UTF-8, should be failed with 1002 / 1007; lws answers with a close of its own.
    got = await p((r) => r.send({ opcode: OP.CLOSE, payload: Buffer.from([0x03]) }));
    assert.ok(got.close !== null, 'no close answer to a 1-byte close payload');
    console.log(`# KNOWN DEVIATION: 1-byte close payload answered with ${got.close === 1005 ? 'an empty close' : `close ${got.close}`}`);
    got = await p((r) => r.send({ opcode: OP.CLOSE, payload: Buffer.from([0x03, 0xe8, 0xc0, 0xaf]) }));
    assert.ok(got.close !== null);
    console.log(`# KNOWN DEVIATION: close reason with invalid UTF-8 answered with close ${got.close}`);
  });
});

test('oversize messages get too_large and are discarded without buffering them', async () => {
  await withServer([], async (srv) => {
    const rss0 = srv.rssKb();
    const r = await rawConnect(srv.port);
    // One frame just over the 8192-byte cap.
    r.send({ opcode: OP.TEXT, payload: Buffer.alloc(8193, 0x20) });
    // A 16 MiB message in 64 KiB fragments: read and thrown away as it comes.
    const chunk = Buffer.alloc(65536, 0x20);
    for (let i = 0; i < 256; i++) r.send({ opcode: i ? OP.CONT : OP.TEXT, fin: i === 255, payload: chunk });
    await until(() => r.json('error').length >= 2, 10000, 'two too_large errors');
    await afterwards(r);
    await r.waitEnd(3000);
    const rss1 = srv.rssKb();
    const errs = r.json('error');
    assert.deepEqual(errs.map((e) => [e.code, e.fatal]), [['too_large', false], ['too_large', false]]);
    assert.ok(r.json('pong').some((p) => p.seq === 99), 'the session did not survive');
    assert.equal(r.closeCode, 1000);
    console.log(`# 8193 B and 16 MiB messages: too_large x2, server RSS ${rss0} -> ${rss1} kB`);
    perfOk(rss1 - rss0 < 4096, `RSS grew by ${rss1 - rss0} kB for a discarded 16 MiB message`);

    // A frame header announcing 2^40 bytes: the connection cannot make progress and is closed
    // by the lag bound (no acks can arrive inside a frame), not held open forever.
    const h = await rawConnect(srv.port);
    const t0 = nowMs();
    h.write(wsFrame({ opcode: OP.TEXT, payload: Buffer.alloc(1000, 0x20), len: 2 ** 40 }));
    await until(() => h.closeCode !== null || h.ended, 9000, 'the endless frame to be cut off');
    console.log(`# 2^40-byte frame header: close ${h.closeCode} after ${fmt((nowMs() - t0) / 1000, 2)} s (${h.json('bye').map((b) => b.reason)})`);
    assert.equal(h.closeCode, 4003);
    h.destroy();
  });
});

test('handshakes the daemon refuses never become sessions', async () => {
  await withServer([], async (srv) => {
    const refused = [
      ['no subprotocol', { protocol: null }, 400],
      ['unknown subprotocol only', { protocol: 'pose.v2' }, 400],
      ['foreign Origin', { extraHeaders: 'Origin: http://evil.example\r\n' }, 403],
      ['another path', { path: '/other' }, 404],
    ];
    for (const [name, opts, status] of refused) {
      const r = new RawWs(srv.port, opts);
      const res = await r.upgradedP.then(() => 'upgraded', (e) => e.message);
      r.destroy();
      // PROTOCOL.md 1: an HTTP answer, no 101 (not a hang-up: see srv_http.c).
      assert.equal(res, `HTTP ${status}`, `${name}: ${res}`);
      console.log(`# ${name}: refused (${res})`);
    }
    const same = new RawWs(srv.port, { extraHeaders: `Origin: http://127.0.0.1:${srv.port}\r\n` });
    await same.upgradedP;
    same.destroy();
    const m = await srv.metrics();
    assert.equal(m.get('stride_handshakes_rejected_total{reason="subprotocol"}'), 2);
    assert.equal(m.get('stride_handshakes_rejected_total{reason="origin"}'), 1);
    assert.equal(m.get('stride_handshakes_rejected_total{reason="path"}'), 1);
  });
});

test('slow HTTP headers (slowloris) are cut off and do not slow anyone else', async () => {
  await withServer([], async (srv) => {
    const N = 60;
    const socks = [];
    const t0 = nowMs();
    for (let i = 0; i < N; i++) {
      const s = new RawWs(srv.port, { protocol: null });
      s.sock.removeAllListeners('connect');
      s.sock.on('connect', () => {
        // Half of them send the request line and then one header byte per second; the other
        // half connect and send nothing at all.
        if (i % 2) return;
        s.sock.write('GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ');
        s.drip = setInterval(() => { if (!s.sock.destroyed) s.sock.write('a'); }, 1000);
      });
      socks.push(s);
    }
    await sleep(1500);
    // Meanwhile a normal client connects quickly and streams.
    const tc = nowMs();
    const c = await connectPose(srv.url);
    const connectMs = nowMs() - tc;
    await until(() => c.frames >= 36, 3000, 'a second of frames for a new client');
    perfOk(connectMs < 1000, `a normal client needed ${fmt(connectMs)} ms to get hello`);
    assert.equal(await httpStatus(`${srv.http}/readyz`), 200);
    // lws drops connections whose headers are not complete after 10 s (timeout_secs_ah_idle).
    await until(() => socks.every((s) => s.ended), 20000, 'every slow connection to be closed');
    const ends = socks.map((s) => (s.endedAt - t0) / 1000);
    for (const s of socks) clearInterval(s.drip);
    console.log(`# ${N} slow-header connections: closed after ${fmt(Math.min(...ends), 1)}..${fmt(Math.max(...ends), 1)} s; ` +
      `a normal client meanwhile got hello in ${fmt(connectMs)} ms`);
    assert.ok(Math.max(...ends) < 15, 'slow connections were held too long');
    assert.ok(socks.every((s) => !s.upgraded));
    await c.close();
  });
});
