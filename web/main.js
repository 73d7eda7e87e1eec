// main.js - wires the viewer together: connection (net.js), pose model from hello
// (skeleton.js), playout (interpolation), scene (viewer.js), steering, terrain panel, HUD,
// recorder and BVH download. Exposes a read-only snapshot as window.__stride for tests.

import { Timer } from 'three';

import { writeBvh } from './bvh.js';
import { encodeControl, encodeReset, encodeTerrain } from './codec.js';
import { Hud } from './hud.js';
import { Connection } from './net.js';
import { Panel } from './panel.js';
import { Playout } from './playout.js';
import { Recorder } from './recorder.js';
import { frameHeading, frameRoot, jointWorldPositions, poseModelFromHello } from './skeleton.js';
import { Steering } from './steer.js';
import { Viewer } from './viewer.js';
import { readState } from './state.js';

const canvas = document.getElementById('view');
const viewer = new Viewer(canvas);
const hud = new Hud();
const conn = new Connection();

let model = null;
let dt = 1 / 36;
let playout = null;
let recorder = null;
let pose = null;
let controlSeq = 0;
let terrainChoice = { kind: 'flat', params: null };
let terrainName = 'flat';
let serverErrors = 0;
let clientErrors = 0;
const latest = { seq: -1, t: NaN, heading: NaN, root: [NaN, NaN, NaN] };
const render = { ticks: 0, held: 0, backwards: 0, t: NaN, lag: NaN, fps: 0 };
let lastBvh = null;
let serverState = null;

const steering = new Steering(viewer, (dir) => conn.send(encodeControl(++controlSeq, dir)));

const panel = new Panel({
    onTerrain(kind, params) {
        terrainChoice = { kind, params };
        conn.send(encodeTerrain(kind, params || undefined));
    },
    onReset() {
        steering.clear();
        conn.send(encodeReset());
    },
    onRecord(on) {
        if (!recorder) return 0;
        if (on) {
            recorder.start();
            return 0;
        }
        return recorder.stop();
    },
    onDownload(seconds) {
        if (!recorder || !model) return 'no frames yet';
        const frames = recorder.frames(seconds);
        if (!frames.length) return 'no frames yet';
        const text = writeBvh(model, frames, dt);
        const stamp = new Date().toISOString().replace(/[:.]/g, '-').slice(0, 19);
        const name = `stride-${conn.session || 'session'}-${stamp}.bvh`;
        const url = URL.createObjectURL(new Blob([text], { type: 'text/plain' }));
        const a = document.createElement('a');
        a.href = url;
        a.download = name;
        document.body.appendChild(a);
        a.click();
        a.remove();
        setTimeout(() => URL.revokeObjectURL(url), 10000);
        const last = frames[frames.length - 1];
        lastBvh = { name, frames: frames.length, dt, bytes: text.length, firstRoot: frameRoot(model, frames[0]),
                    lastRoot: frameRoot(model, last), lastHeading: frameHeading(model, last),
                    lastJoints: jointWorldPositions(model, last) };
        recorder.clearTake();
        return `saved ${frames.length} frames (${(frames.length * dt).toFixed(1)} s)`;
    },
});

conn.addEventListener('status', (e) => {
    const s = e.detail;
    if (s.state === 'waiting') {
        const secs = Math.max(1, Math.round(s.retryInMs / 1000));
        hud.connection(`Disconnected (${s.reason || 'connection lost'}): reconnecting in ${secs} s, attempt ${s.attempt}`);
    } else if (s.state === 'connecting' && s.attempt > 0) {
        hud.connection(`Reconnecting (attempt ${s.attempt})…`);
    } else if (s.state === 'live') {
        hud.connection('');
    }
});

conn.addEventListener('hello', (e) => {
    const m = e.detail;
    try {
        model = poseModelFromHello(m.skeleton);
    } catch (err) {
        clientErrors++;
        console.error(err.message);
        hud.flash(err.message, 10);
        conn.stop();
        return;
    }
    dt = Number(m.dt) > 0 ? Number(m.dt) : 1 / (Number(m.rate_hz) || 36);
    playout = new Playout(model, dt);
    recorder = new Recorder(model, dt);
    pose = new Float32Array(model.ndof);
    viewer.setSkeleton(model);
    viewer.setTerrain([]);
    viewer.setFootsteps(null, null);
    panel.allow(m.terrains);
    serverState = null;
    terrainName = 'flat';
    // A new session starts on flat ground at the origin: restore the user's terrain choice.
    if (terrainChoice.kind !== 'flat') conn.send(encodeTerrain(terrainChoice.kind, terrainChoice.params));
    steering.clear();
});

conn.addEventListener('frame', (e) => {
    const { frame, arrivalMs } = e.detail;
    if (!model) return;
    if (frame.ndof < model.ndof) {
        clientErrors++;
        console.error(`frame has ${frame.ndof} DOFs, hello said ${model.ndof}`);
        return;
    }
    playout.push(frame.seq, frame.t, frame.q, arrivalMs);
    recorder.push(frame.seq, frame.q);
    latest.seq = frame.seq;
    latest.t = frame.t;
    latest.heading = frameHeading(model, frame.q);
    frameRoot(model, frame.q, latest.root);
    steering.update(latest.root);
});

conn.addEventListener('state', (e) => {
    serverState = readState(e.detail);
    if (serverState.features) viewer.setTerrain(serverState.features);
    if (serverState.terrain) terrainName = serverState.terrain;
    viewer.setFootsteps(serverState.footCurrent, serverState.footNext);
});

conn.addEventListener('error', (e) => {
    const m = e.detail;
    serverErrors++;
    console.warn(`server error ${m.code}: ${m.message}`);
    hud.flash(`${m.code}: ${m.message}`, 5);
});

const timer = new Timer();
timer.connect(document);
let hudAt = 0;
let frameCount = 0;
let fpsAt = 0;

function animate(ts)
{
    timer.update(ts);
    const delta = timer.getDelta();
    const now = performance.now();
    if (playout) {
        const r = playout.sample(now, pose);
        if (r) {
            if (r.t < render.t) render.backwards++;
            if (r.held) render.held++;
            render.ticks++;
            render.t = r.t;
            render.lag = r.lag;
            viewer.setPose(pose);
        }
    }
    const desired = steering.dir || (serverState && serverState.desiredDir) || null;
    viewer.setDesired(desired);
    viewer.setTarget(steering.target);
    viewer.render(delta);
    frameCount++;
    if (now - fpsAt >= 1000) {
        render.fps = Math.round((frameCount * 1000) / (now - fpsAt));
        frameCount = 0;
        fpsAt = now;
    }
    if (now - hudAt > 250) {
        hudAt = now;
        hud.update({ state: conn.state, session: conn.session, fps: conn.fps(now), rttMs: conn.rttMs,
                     dropped: conn.dropped, heading: latest.heading, terrain: terrainName });
    }
}
viewer.renderer.setAnimationLoop(animate);
conn.start();

// Read-only snapshot for tests and debugging: every read returns fresh copies.
const snapshot = {};
const getters = {
    state: () => conn.state,
    session: () => conn.session,
    frames: () => conn.frames,
    lastSeq: () => latest.seq,
    t: () => latest.t,
    dropped: () => conn.dropped,
    fps: () => conn.fps(),
    rttMs: () => conn.rttMs,
    reconnects: () => conn.reconnects,
    heading: () => latest.heading,
    root: () => latest.root.slice(),
    desired: () => (steering.dir ? steering.dir.slice() : null),
    controlsSent: () => steering.sent,
    terrain: () => terrainName,
    terrainFeatures: () => JSON.parse(JSON.stringify(viewer.terrainFeatures)),
    footsteps: () => (serverState ? { current: serverState.footCurrent, next: serverState.footNext } : null),
    render: () => ({ ...render }),
    serverErrors: () => serverErrors,
    clientErrors: () => clientErrors,
    lastBvh: () => (lastBvh ? JSON.parse(JSON.stringify(lastBvh)) : null),
    ndof: () => (model ? model.ndof : 0),
    joints: () => (model ? model.joints.map((j) => j.name) : []),
    // Client pixel of a world point (for tests that click on the ground), or null.
    project: () => (p) => viewer.project(p),
};
for (const [k, get] of Object.entries(getters)) Object.defineProperty(snapshot, k, { get, enumerable: true });
Object.freeze(snapshot);
Object.defineProperty(window, '__stride', { value: snapshot, writable: false, configurable: false });
