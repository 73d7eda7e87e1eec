// observer_worker.mjs - runs N well-behaved pose.v1 clients in a worker thread (see Observers
// in faults.mjs) and reports their frame arrival times on request.
import { parentPort, workerData } from 'node:worker_threads';
import { connectPose } from './faults.mjs';

const { url, n, ack } = workerData;
const clients = [];
try {
  for (let i = 0; i < n; i++) clients.push(await connectPose(url, { ack }));
  parentPort.postMessage({ ready: true });
} catch (e) {
  parentPort.postMessage({ error: `observer connect: ${e.message}` });
}
const snapshot = () => clients.map((c) => ({ times: c.times, seqs: c.seqs, closed: c.closed, frames: c.frames, session: c.hello?.session }));
parentPort.on('message', async ({ id, cmd, headers }) => {
  if (cmd === 'collect') parentPort.postMessage({ id, clients: snapshot() });
  else if (cmd === 'add') {
    try {
      const c = await connectPose(url, { ack, headers });
      clients.push(c);
      parentPort.postMessage({ id, index: clients.length - 1, session: c.hello.session });
    } catch (e) {
      parentPort.postMessage({ id, error: e.message });
    }
  }
  else if (cmd === 'close') {
    await Promise.all(clients.map((c) => c.close()));
    parentPort.postMessage({ id, clients: snapshot() });
  }
});
