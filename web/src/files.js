// What the page exports: the drill as a TOML file the CLI loads, the time series as CSV with
// the CLI's `name [unit]` headers.
export function download(name, text, type) {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

export function safeName(name) {
  return name.replace(/[^A-Za-z0-9._-]+/g, '_').slice(0, 80) || 'drill';
}

export function seriesCsv(series) {
  const header = ['time [s]', ...series.columns.map(([n, u]) => `${n} [${u || '-'}]`)].join(',');
  const ncol = series.columns.length;
  const lines = [header];
  for (let i = 0; i < series.time.length; i++) {
    const row = [series.time[i]];
    for (let j = 0; j < ncol; j++) row.push(series.values[i * ncol + j]);
    lines.push(row.join(','));
  }
  return `${lines.join('\n')}\n`;
}
