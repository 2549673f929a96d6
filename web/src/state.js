// The page's state and its URL: `?set=reference&S_R=30.5&duration=1` reproduces a view. A
// change is kept as typed, under the key typed (a paper symbol takes a bare number in its
// display unit, a canonical name in SI or with a unit), as `rockdrill simulate --set` reads it.
// The comparison run B is the same with a `b.` prefix (`b.set=reference&b.S_R=26.5`).
const RESERVED = new Set(['set', 'duration']);

export const DEFAULT_DURATION = '1';

export function emptyDrill(set = 'reference') {
  return { set, file: null, fileName: null, changes: [] };
}

function drillFrom(params, prefix, builtins) {
  const set = params.get(`${prefix}set`) || 'reference';
  const drill = emptyDrill(set);
  for (const [key, value] of params) {
    if (!key.startsWith(prefix)) continue;
    const name = key.slice(prefix.length);
    if (RESERVED.has(name) || (prefix === '' && name.startsWith('b.'))) continue;
    drill.changes.push([name, value]);
  }
  drill.unknownSet = builtins.includes(set) ? null : set;
  return drill;
}

export function fromUrl(search, builtins) {
  const params = new URLSearchParams(search);
  const state = { a: drillFrom(params, '', builtins), b: null, duration: params.get('duration') || DEFAULT_DURATION };
  if ([...params.keys()].some((k) => k.startsWith('b.'))) state.b = drillFrom(params, 'b.', builtins);
  return state;
}

export function toUrl(state) {
  const params = new URLSearchParams();
  const put = (drill, prefix) => {
    params.set(`${prefix}set`, drill.set);
    for (const [k, v] of drill.changes) params.set(`${prefix}${k}`, v);
  };
  put(state.a, '');
  params.set('duration', state.duration);
  if (state.b) put(state.b, 'b.');
  return `?${params.toString()}`;
}

// The changes with `key` set to `text` (replacing the same parameter given under another key).
export function withChange(changes, key, text, sameParameter) {
  const out = changes.filter(([k]) => !sameParameter(k));
  out.push([key, text]);
  return out;
}
