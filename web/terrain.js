// terrain.js - the terrain features the server reports, in the shape of core/terrain.h, and
// the ground height under a point (what the page needs to lay markers and the arrow on the
// surface). Pure: no DOM.
//
// Feature forms (metres, radians; heading 0 = the flight climbs toward +Z):
//   { kind: 'stairs', x, z, heading, rise, run, width, count, down, landing }
//     x, z: the first step's front edge, centre of its width. Up: step i covers
//     [i*run, (i+1)*run] along the flight at height (i+1)*rise, then a landing of depth
//     `landing` at count*rise. Down: a landing of depth `landing` at count*rise ends at the
//     first edge, then step i at (count-1-i)*rise.
//   { kind: 'box', x, z, heading, sx, sz, height }

// Along-flight intervals and heights of a staircase: [{ from, to, h }].
export function stairSteps(f)
{
    const out = [];
    const n = f.count | 0;
    if (!f.down) {
        for (let i = 0; i < n; i++) out.push({ from: i * f.run, to: (i + 1) * f.run, h: (i + 1) * f.rise });
        if (f.landing > 0) out.push({ from: n * f.run, to: n * f.run + f.landing, h: n * f.rise });
    } else {
        if (f.landing > 0) out.push({ from: -f.landing, to: 0, h: n * f.rise });
        for (let i = 0; i < n; i++) out.push({ from: i * f.run, to: (i + 1) * f.run, h: (n - 1 - i) * f.rise });
    }
    return out;
}

// Ground height under (x, z): the highest feature surface covering it, or 0.
export function terrainHeight(features, x, z)
{
    let h = 0;
    for (const f of features || []) {
        const s = Math.sin(f.heading || 0);
        const c = Math.cos(f.heading || 0);
        const dx = x - f.x;
        const dz = z - f.z;
        // Feature frame: `along` the heading, `across` to its left.
        const along = dx * s + dz * c;
        const across = dx * c - dz * s;
        if (f.kind === 'box') {
            if (Math.abs(across) <= f.sx / 2 && Math.abs(along) <= f.sz / 2) h = Math.max(h, f.height);
        } else if (f.kind === 'stairs' && Math.abs(across) <= f.width / 2) {
            for (const st of stairSteps(f)) if (along >= st.from && along < st.to) h = Math.max(h, st.h);
        }
    }
    return h;
}
