// A curve of y against x on a canvas (uPlot's x axis must rise; the control chamber's loop goes
// back and forth): axes with ticks, the curves (points a curve does not `keep` break it),
// vertical marks with their names, and a legend.
function ticks(lo, hi, count = 6) {
  const span = hi - lo || 1;
  const raw = span / count;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw);
  const out = [];
  for (let t = Math.ceil(lo / step) * step; t <= hi + 1e-9 * span; t += step) out.push(Number(t.toPrecision(12)));
  return out;
}

function extent(values, extra = []) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const v of values) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  for (const v of extra) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (!Number.isFinite(lo)) return [0, 1];
  const pad = 0.04 * (hi - lo || 1);
  return [lo - pad, hi + pad];
}

export function drawXY(node, { title, xlabel, ylabel, curves, marks, width, height }) {
  const ratio = window.devicePixelRatio || 1;
  const canvas = document.createElement('canvas');
  canvas.width = width * ratio;
  canvas.height = height * ratio;
  canvas.style.width = `${width}px`;
  canvas.style.height = `${height}px`;
  const ctx = canvas.getContext('2d');
  ctx.scale(ratio, ratio);
  const m = { left: 60, right: 12, top: 26, bottom: 40 };
  const [x0, x1] = extent(curves.flatMap((c) => Array.from(c.xs)), marks.map((mk) => mk[0]));
  const [y0, y1] = extent(curves.flatMap((c) => Array.from(c.ys)));
  const px = (x) => m.left + ((x - x0) / (x1 - x0)) * (width - m.left - m.right);
  const py = (y) => height - m.bottom - ((y - y0) / (y1 - y0)) * (height - m.top - m.bottom);
  ctx.font = '12px sans-serif';
  ctx.fillStyle = '#222';
  ctx.textAlign = 'center';
  ctx.fillText(title, width / 2, 16);
  ctx.strokeStyle = '#ddd';
  ctx.lineWidth = 1;
  for (const t of ticks(x0, x1)) {
    ctx.beginPath(); ctx.moveTo(px(t), m.top); ctx.lineTo(px(t), height - m.bottom); ctx.stroke();
    ctx.fillText(String(t), px(t), height - m.bottom + 14);
  }
  ctx.textAlign = 'right';
  for (const t of ticks(y0, y1)) {
    ctx.beginPath(); ctx.moveTo(m.left, py(t)); ctx.lineTo(width - m.right, py(t)); ctx.stroke();
    ctx.fillText(String(t), m.left - 4, py(t) + 4);
  }
  ctx.textAlign = 'center';
  ctx.fillText(xlabel, (m.left + width - m.right) / 2, height - 6);
  ctx.save();
  ctx.translate(14, (m.top + height - m.bottom) / 2);
  ctx.rotate(-Math.PI / 2);
  ctx.fillText(ylabel, 0, 0);
  ctx.restore();
  for (const [x, label] of marks) {
    ctx.strokeStyle = '#444';
    ctx.setLineDash([5, 4]);
    ctx.beginPath(); ctx.moveTo(px(x), m.top); ctx.lineTo(px(x), height - m.bottom); ctx.stroke();
    ctx.setLineDash([]);
    ctx.save();
    ctx.translate(px(x) + 12, m.top + 4);
    ctx.rotate(Math.PI / 2);
    ctx.textAlign = 'left';
    ctx.fillStyle = '#444';
    ctx.fillText(label, 0, 0);
    ctx.restore();
  }
  curves.forEach((c) => {
    ctx.strokeStyle = c.color;
    ctx.lineWidth = 1.2;
    ctx.setLineDash(c.dash ? [6, 4] : []);
    ctx.beginPath();
    let pen = false;
    for (let i = 0; i < c.xs.length; i++) {
      if (!c.keep(i)) { pen = false; continue; }
      if (pen) ctx.lineTo(px(c.xs[i]), py(c.ys[i])); else ctx.moveTo(px(c.xs[i]), py(c.ys[i]));
      pen = true;
    }
    ctx.stroke();
  });
  ctx.setLineDash([]);
  ctx.textAlign = 'left';
  ctx.fillStyle = 'rgba(255, 255, 255, 0.85)';
  ctx.fillRect(width - m.right - 156, m.top - 4, 154, 15 * curves.length + 6);
  curves.forEach((c, k) => {
    const y = m.top + 6 + 15 * k;
    ctx.strokeStyle = c.color;
    ctx.setLineDash(c.dash ? [6, 4] : []);
    ctx.beginPath(); ctx.moveTo(width - m.right - 150, y); ctx.lineTo(width - m.right - 125, y); ctx.stroke();
    ctx.setLineDash([]);
    ctx.fillStyle = '#222';
    ctx.fillText(c.label, width - m.right - 120, y + 4);
  });
  node.replaceChildren(canvas);
}
