// Numbers as the CLI's tables show them: the core declares a Python format per output
// ("{:.3f}", "{:.1%}").
export function formatted(value, format) {
  if (value === null || value === undefined || Number.isNaN(value)) return 'n/a';
  const m = /^\{:\.(\d+)([f%])\}$/.exec(format || '');
  if (!m) return String(value);
  const digits = Number(m[1]);
  return m[2] === '%' ? `${(value * 100).toFixed(digits)}%` : value.toFixed(digits);
}

export function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') node.className = v;
    else if (k === 'text') node.textContent = v;
    else if (k.startsWith('on')) node.addEventListener(k.slice(2), v);
    else if (v !== undefined && v !== null && v !== false) node.setAttribute(k, v === true ? '' : v);
  }
  for (const c of children) if (c !== null && c !== undefined) node.append(c);
  return node;
}
