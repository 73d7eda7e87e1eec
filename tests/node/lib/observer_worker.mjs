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
const snapshot = () => clients.map((c) => ({ times: c.times, seqs: c.seqs, closed: c.closed, frames: c.frames }));
parentPort.on('message', async ({ id, cmd }) => {
  if (cmd === 'collect') parentPort.postMessage({ id, clients: snapshot() });
  else if (cmd === 'close') {
    await Promise.all(clients.map((c) => c.close()));
    parentPort.postMessage({ id, clients: snapshot() });
  }
});
