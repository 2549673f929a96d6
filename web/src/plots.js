// The curves of a run (A) and the comparison (B, dashed) over the last cycles: time series
// with uPlot, the control chamber against the piston's displacement on a canvas of its own.
import uPlot from 'uplot';
import { drawXY } from './xyplot.js';

const COLORS = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd'];
const CYCLES = 3;

// The indices [i0, i1) of the samples in the last `cycles` blow cycles (all with fewer blows).
export function windowOf(run, blowTime) {
  const time = run.series.time;
  const n = run.blows.length;
  if (n < CYCLES + 1) return [0, time.length];
  const t0 = run.blows[n - CYCLES - 1][blowTime];
  const t1 = run.blows[n - 1][blowTime] + 0.002;
  let i0 = 0;
  while (i0 < time.length && time[i0] < t0) i0++;
  let i1 = i0;
  while (i1 < time.length && time[i1] <= t1) i1++;
  return [i0, i1];
}

function column(run, name) {
  return run.series.columns.findIndex(([c]) => c === name);
}

// The column's values in the window, times `factor`.
export function windowed(run, win, name, factor) {
  const j = column(run, name);
  const ncol = run.series.columns.length;
  const out = new Float64Array(win[1] - win[0]);
  for (let i = win[0]; i < win[1]; i++) out[i - win[0]] = run.series.values[i * ncol + j] * factor;
  return out;
}

const PANELS = [
  { id: 'plot-piston', title: 'piston displacement from the impact point', unit: 'mm', curves: [['piston_position', 'piston', 1e3]] },
  { id: 'plot-velocity', title: 'piston velocity (rearward +)', unit: 'm/s', curves: [['piston_velocity', 'piston', 1]] },
  { id: 'plot-spool', title: 'spool position (from the return position)', unit: 'mm', curves: [['spool_position', 'spool', 1e3]] },
  {
    id: 'plot-pressures', title: 'pressures', unit: 'MPa',
    curves: [['front_pressure', 'front', 1e-6], ['rear_pressure', 'rear', 1e-6], ['supply_pressure', 'supply', 1e-6], ['control_pressure', 'control', 1e-6]],
  },
];

function padded(values, n) {
  const out = new Array(n).fill(null);
  if (values) for (let i = 0; i < values.length && i < n; i++) out[i] = values[i];
  return out;
}

export class Plots {
  constructor(root) {
    this.root = root;
    this.charts = new Map();
  }

  width(node) {
    return Math.max(320, Math.floor(node.clientWidth || 600) - 8);
  }

  // runs: {a, b} with the results and their windows.
  draw(runs, blowTime, params) {
    const list = [['A', runs.a], ['B', runs.b]].filter(([, r]) => r && r.series);
    if (!list.length) return;
    const dt = 1e3 * (list[0][1].series.time[1] - list[0][1].series.time[0]);
    const wins = list.map(([, r]) => windowOf(r, blowTime));
    const n = Math.max(...wins.map((w) => w[1] - w[0]));
    const x = Array.from({ length: n }, (_, i) => i * dt);
    for (const panel of PANELS) {
      const node = this.root.querySelector(`#${panel.id}`);
      const series = [{ label: 'time in window [ms]' }];
      const data = [x];
      list.forEach(([label, run], k) => {
        panel.curves.forEach(([name, curve, factor], c) => {
          series.push({ label: `${curve} ${label}`, stroke: COLORS[c % COLORS.length], width: 1.3, dash: k ? [6, 4] : undefined });
          data.push(padded(windowed(run, wins[k], name, factor), n));
        });
      });
      this.plot(node, panel, series, data);
    }
    this.drawControlChamber(list, wins, params);
    this.drawGauge(list);
  }

  plot(node, panel, series, data) {
    const old = this.charts.get(panel.id);
    if (old) old.destroy();
    const opts = {
      title: `${panel.title} [${panel.unit}]`, width: this.width(node), height: 220,
      scales: { x: { time: false } }, series, legend: { live: false },
      axes: [{ label: panel.xlabel || 'time in window [ms]' }, { label: panel.unit, size: 60 }],
    };
    node.replaceChildren();
    this.charts.set(panel.id, new uPlot(opts, data, node));
  }

  drawControlChamber(list, wins, params) {
    const node = this.root.querySelector('#plot-control-chamber');
    const curves = [];
    list.forEach(([label, run], k) => {
      const xs = windowed(run, wins[k], 'piston_position', 1e3);
      const ys = windowed(run, wins[k], 'control_pressure', 1e-6);
      const v = windowed(run, wins[k], 'piston_velocity', 1);
      curves.push({ label: `return stroke ${label}`, color: COLORS[0], dash: k > 0, xs, ys, keep: (i) => v[i] >= 0 });
      curves.push({ label: `impact stroke ${label}`, color: COLORS[1], dash: k > 0, xs, ys, keep: (i) => v[i] < 0 });
      if (k === 0) curves.push({ label: 'supply', color: '#aaa', xs, ys: windowed(run, wins[k], 'supply_pressure', 1e-6), keep: () => true });
    });
    const marks = [[params.stroke_signal_position_m * 1e3, 'stroke signal'], [params.return_signal_position_m * 1e3, 'return signal S_R']];
    drawXY(node, {
      title: 'control chamber against piston displacement', xlabel: 'piston displacement from the impact point [mm]',
      ylabel: 'control chamber pressure [MPa]', curves, marks, width: this.width(node), height: 300,
    });
  }

  drawGauge(list) {
    const node = this.root.querySelector('#plot-gauge');
    const withGauge = list.filter(([, r]) => r.gauge);
    if (!withGauge.length) {
      node.replaceChildren(document.createTextNode('No gauge trace: it is kept for wave-contact runs of at most 5 s.'));
      return;
    }
    const n = Math.max(...withGauge.map(([, r]) => r.gauge.time_s.length));
    const g0 = withGauge[0][1].gauge;
    const dt = g0.time_s.length > 1 ? g0.time_s[1] - g0.time_s[0] : 1e-6;
    const series = [{ label: 'time from impact [ms]' }];
    const data = [Array.from({ length: n }, (_, i) => (g0.time_s[0] + i * dt) * 1e3)];
    withGauge.forEach(([label, run], k) => {
      [['force_N', 'measured'], ['incident_N', 'incident'], ['reflected_N', 'reflected']].forEach(([key, curve], c) => {
        series.push({ label: `${curve} ${label}`, stroke: ['#000', COLORS[0], COLORS[1]][c], width: 1.2, dash: k ? [6, 4] : undefined });
        data.push(padded(Array.from(run.gauge[key], (f) => f * 1e-3), n));
      });
    });
    const at = (g0.position_m * 1e3).toFixed(0);
    this.plot(node, { id: 'plot-gauge', title: `strain gauge at ${at} mm, last blow: force`, unit: 'kN', xlabel: 'time from impact [ms]' }, series, data);
  }
}
