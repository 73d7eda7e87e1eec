// state.js - reads the server's low-rate `state` message (PROTOCOL.md) into what the page
// draws: terrain name and features (terrain.js form), footstep markers, desired direction.
// Pure: no DOM.

const vec3 = (v) => (Array.isArray(v) && v.length === 3 && v.every(Number.isFinite) ? v.slice() : null);

function feature(f)
{
    if (!f || typeof f !== 'object') return null;
    const num = (v, d = 0) => (Number.isFinite(v) ? v : d);
    if (f.kind === 'stairs') {
        return { kind: 'stairs', x: num(f.x), z: num(f.z), heading: num(f.heading), rise: num(f.rise),
                 run: num(f.run), width: num(f.width, 1), count: num(f.count) | 0, down: f.down ? 1 : 0,
                 landing: num(f.landing) };
    }
    if (f.kind === 'box') {
        return { kind: 'box', x: num(f.x), z: num(f.z), heading: num(f.heading), sx: num(f.sx),
                 sz: num(f.sz), height: num(f.height) };
    }
    return null;
}

export function readState(m)
{
    const out = { terrain: null, features: null, footCurrent: null, footNext: null, desiredDir: null };
    const t = m.terrain;
    if (t && typeof t === 'object') {
        out.terrain = typeof t.kind === 'string' ? t.kind : null;
        if (Array.isArray(t.features)) out.features = t.features.map(feature).filter(Boolean);
    } else if (typeof t === 'string') {
        out.terrain = t;
    }
    const fs = m.footsteps || m.feet || {};
    out.footCurrent = vec3(m.foot_current) || vec3(fs.current);
    out.footNext = vec3(m.foot_next) || vec3(fs.next);
    const dh = m.desired_heading;
    if (Number.isFinite(dh)) out.desiredDir = [Math.sin(dh), Math.cos(dh)];
    return out;
}
