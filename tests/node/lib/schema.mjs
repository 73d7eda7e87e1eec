// schema.mjs - a small JSON Schema (draft 2020-12) validator covering exactly the keywords
// protocol/schema/*.json uses, so the tests need no extra npm package. Unknown keywords throw,
// so a schema edit that needs more support fails loudly instead of passing silently.
import { readFileSync, readdirSync } from 'node:fs';
import path from 'node:path';

const KNOWN = new Set(['$schema', '$id', '$defs', '$ref', 'title', 'description', 'type', 'const', 'enum',
  'properties', 'required', 'additionalProperties', 'items', 'minItems', 'maxItems', 'minimum', 'maximum',
  'exclusiveMinimum', 'pattern', 'minLength', 'minProperties', 'oneOf', 'anyOf', 'not', 'if', 'then', 'else']);

export class Schemas {
  constructor(dir) {
    this.byId = new Map();
    for (const f of readdirSync(dir).filter((f) => f.endsWith('.json'))) {
      const s = JSON.parse(readFileSync(path.join(dir, f), 'utf8'));
      this.byId.set(s.$id, s);
    }
  }
  get(file) {
    for (const [id, s] of this.byId) if (id.endsWith('/' + file)) return s;
    throw new Error(`no schema ${file}`);
  }
  // Returns a list of error strings (empty = valid).
  validate(file, value) { const errs = []; this.check(this.get(file), value, '', this.get(file).$id, errs); return errs; }

  resolve(ref, baseId) {
    const [file, frag] = ref.split('#');
    const base = file ? new URL(file, baseId).href : baseId;
    let s = this.byId.get(base);
    if (!s) throw new Error(`unresolved $ref ${ref} from ${baseId}`);
    if (frag) for (const part of frag.split('/').filter(Boolean)) s = s[part];
    return { schema: s, base };
  }

  check(s, v, at, base, errs) {
    if (s === true) return;
    if (s === false) { errs.push(`${at}: not allowed`); return; }
    for (const k of Object.keys(s)) if (!KNOWN.has(k)) throw new Error(`schema keyword ${k} not supported`);
    if (s.$ref) { const r = this.resolve(s.$ref, base); this.check(r.schema, v, at, r.base, errs); }
    const t = typeOf(v);
    if (s.type) { const ts = [].concat(s.type); if (!ts.some((x) => x === t || (x === 'number' && t === 'integer'))) errs.push(`${at}: type ${t}, want ${ts}`); }
    if ('const' in s && !deepEq(s.const, v)) errs.push(`${at}: want const ${JSON.stringify(s.const)}`);
    if (s.enum && !s.enum.some((e) => deepEq(e, v))) errs.push(`${at}: ${JSON.stringify(v)} not in enum`);
    if (t === 'number' || t === 'integer') {
      if (s.minimum !== undefined && v < s.minimum) errs.push(`${at}: ${v} < ${s.minimum}`);
      if (s.maximum !== undefined && v > s.maximum) errs.push(`${at}: ${v} > ${s.maximum}`);
      if (s.exclusiveMinimum !== undefined && v <= s.exclusiveMinimum) errs.push(`${at}: ${v} <= ${s.exclusiveMinimum}`);
    }
    if (t === 'string') {
      if (s.pattern && !new RegExp(s.pattern, 'u').test(v)) errs.push(`${at}: does not match ${s.pattern}`);
      if (s.minLength !== undefined && [...v].length < s.minLength) errs.push(`${at}: too short`);
    }
    if (t === 'array') {
      if (s.minItems !== undefined && v.length < s.minItems) errs.push(`${at}: ${v.length} items < ${s.minItems}`);
      if (s.maxItems !== undefined && v.length > s.maxItems) errs.push(`${at}: ${v.length} items > ${s.maxItems}`);
      if (s.items) v.forEach((x, i) => this.check(s.items, x, `${at}/${i}`, base, errs));
    }
    if (t === 'object') {
      const keys = Object.keys(v);
      if (s.minProperties !== undefined && keys.length < s.minProperties) errs.push(`${at}: too few properties`);
      for (const r of s.required || []) if (!(r in v)) errs.push(`${at}: missing ${r}`);
      for (const k of keys) {
        if (s.properties && k in s.properties) this.check(s.properties[k], v[k], `${at}/${k}`, base, errs);
        else if (s.additionalProperties !== undefined) this.check(s.additionalProperties, v[k], `${at}/${k}`, base, errs);
      }
    }
    const sub = (x) => { const e = []; this.check(x, v, at, base, e); return e.length === 0; };
    if (s.oneOf) { const n = s.oneOf.filter(sub).length; if (n !== 1) errs.push(`${at}: matches ${n} of oneOf`); }
    if (s.anyOf && !s.anyOf.some(sub)) errs.push(`${at}: matches none of anyOf`);
    if (s.not && sub(s.not)) errs.push(`${at}: matches not`);
    if (s.if) { if (sub(s.if)) { if (s.then) this.check(s.then, v, at, base, errs); } else if (s.else) this.check(s.else, v, at, base, errs); }
  }
}

function typeOf(v) {
  if (v === null) return 'null';
  if (Array.isArray(v)) return 'array';
  if (typeof v === 'number') return Number.isInteger(v) ? 'integer' : 'number';
  return typeof v;
}
function deepEq(a, b) { return JSON.stringify(a) === JSON.stringify(b); }
