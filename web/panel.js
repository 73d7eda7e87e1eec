// panel.js - the terrain panel (flat, stairs up, stairs down, up-and-over and boxes layouts,
// step presets, rise/run/count sliders) and the recording controls (Record / Stop, Download
// BVH of the last N seconds). It reports what the user chose through callbacks; main.js
// places the layout and sends the messages.

const $ = (id) => document.getElementById(id);

export const PRESETS = {
    standard: { rise: 0.17, run: 0.28, count: 8 },
    gentle: { rise: 0.12, run: 0.35, count: 8 },
    steep: { rise: 0.22, run: 0.25, count: 6 },
    long: { rise: 0.15, run: 0.3, count: 16 },
};

export class Panel {
    // onTerrain(kind, params, refresh) for every terrain choice (refresh: only the step
    // sizes changed, keep the layout where it is); onReset(); onRecord(on) -> frames recorded
    // when turning off; onDownload(seconds) -> a line to show.
    constructor({ onTerrain, onReset, onRecord, onDownload })
    {
        this.kind = 'flat';
        this.onTerrain = onTerrain;
        this.sliders = { rise: $('rise'), run: $('run'), count: $('count') };
        this.preset = $('preset');
        this.buttons = [...document.querySelectorAll('button[data-terrain]')];
        this.info = $('rec-info');
        this.debounce = 0;

        for (const b of this.buttons) b.addEventListener('click', () => this.choose(b.dataset.terrain));
        this.preset.addEventListener('change', () => {
            const p = PRESETS[this.preset.value];
            if (!p) return;
            for (const k of Object.keys(this.sliders)) this.sliders[k].value = String(p[k]);
            this.showValues();
            if (this.usesSteps()) this.send(true);
        });
        for (const s of Object.values(this.sliders)) {
            s.addEventListener('input', () => {
                this.preset.value = '';
                this.showValues();
                if (!this.usesSteps()) return;
                clearTimeout(this.debounce);
                this.debounce = setTimeout(() => this.send(true), 250);
            });
        }
        // After a slider or select is used, give the keys back to steering.
        for (const el of [...Object.values(this.sliders), this.preset]) el.addEventListener('change', () => el.blur());
        $('reset').addEventListener('click', () => onReset());
        const rec = $('record');
        rec.addEventListener('click', () => {
            const on = !rec.classList.contains('recording');
            const n = onRecord(on);
            rec.classList.toggle('recording', on);
            rec.textContent = on ? 'Stop' : 'Record';
            this.info.textContent = on ? 'recording…' : `recorded ${n} frames: Download BVH saves them`;
        });
        $('download').addEventListener('click', () => {
            const secs = Math.min(Math.max(Number($('seconds').value) || 10, 1), 120);
            this.info.textContent = onDownload(secs);
        });
        this.showValues();
        this.mark();
    }

    params()
    {
        return {
            rise: Number(this.sliders.rise.value),
            run: Number(this.sliders.run.value),
            count: Number(this.sliders.count.value),
        };
    }

    choose(kind)
    {
        this.kind = kind;
        this.mark();
        this.send(false);
    }

    usesSteps()
    {
        return this.kind === 'stairs_up' || this.kind === 'stairs_down' || this.kind === 'up_and_over';
    }

    send(refresh)
    {
        this.onTerrain(this.kind, this.params(), refresh);
    }

    // Shows a kind as current without sending (after a reconnect or a rejected message).
    set(kind)
    {
        this.kind = kind;
        this.mark();
    }

    mark()
    {
        for (const b of this.buttons) b.classList.toggle('active', b.dataset.terrain === this.kind);
    }

    showValues()
    {
        const p = this.params();
        $('rise-out').textContent = `${Math.round(p.rise * 100)} cm`;
        $('run-out').textContent = `${Math.round(p.run * 100)} cm`;
        $('count-out').textContent = String(p.count);
    }
}
