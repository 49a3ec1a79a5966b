// The scaling chart of the benchmark: time per step against joints, log-log, one line per engine.
// scalingChart(series, { title, machine }) -> SVG text; series: [{ label, color, points: [[joints, us]] }].
// No dependency: the SVG is written by hand (axes at powers of ten, a legend, the machine named).

const W = 720, H = 440, M = { left: 70, right: 20, top: 44, bottom: 58 };

const log10 = Math.log10;
const esc = (s) => String(s).replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;');

/** 10 -> "10", 1e5 -> "100k", 0.1 -> "0.1", 1e3 us -> "1 ms" with `unit`. */
function label(v, unit) {
  if (unit === 'us') {
    if (v >= 1e6) return `${v / 1e6} s`;
    if (v >= 1e3) return `${v / 1e3} ms`;
    return `${v} µs`;
  }
  if (v >= 1e6) return `${v / 1e6}M`;
  if (v >= 1e3) return `${v / 1e3}k`;
  return String(v);
}

export function scalingChart(series, { title = 'Time per step', machine = '' } = {}) {
  const pts = series.flatMap((s) => s.points).filter(([x, y]) => x > 0 && y > 0);
  const x0 = Math.floor(log10(Math.min(...pts.map((p) => p[0])))), x1 = Math.ceil(log10(Math.max(...pts.map((p) => p[0]))));
  const y0 = Math.floor(log10(Math.min(...pts.map((p) => p[1])))), y1 = Math.ceil(log10(Math.max(...pts.map((p) => p[1]))));
  const pw = W - M.left - M.right, ph = H - M.top - M.bottom;
  const sx = (x) => M.left + ((log10(x) - x0) / (x1 - x0)) * pw;
  const sy = (y) => M.top + ph - ((log10(y) - y0) / (y1 - y0)) * ph;
  const out = [];
  out.push(`<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" viewBox="0 0 ${W} ${H}" font-family="sans-serif" font-size="12">`);
  out.push(`<rect width="${W}" height="${H}" fill="#fff"/>`);
  out.push(`<text x="${W / 2}" y="22" text-anchor="middle" font-size="15" font-weight="bold">${esc(title)}</text>`);
  // Grid and ticks at powers of ten (and a faint line at 2x and 5x).
  for (let e = x0; e <= x1; e++) {
    for (const m of [1, 2, 5]) {
      const v = m * 10 ** e;
      if (log10(v) > x1 + 1e-9) continue;
      const x = sx(v).toFixed(1);
      out.push(`<line x1="${x}" y1="${M.top}" x2="${x}" y2="${M.top + ph}" stroke="${m === 1 ? '#ccc' : '#eee'}"/>`);
      if (m === 1) out.push(`<text x="${x}" y="${M.top + ph + 18}" text-anchor="middle">${label(v)}</text>`);
    }
  }
  for (let e = y0; e <= y1; e++) {
    for (const m of [1, 2, 5]) {
      const v = m * 10 ** e;
      if (log10(v) > y1 + 1e-9) continue;
      const y = sy(v).toFixed(1);
      out.push(`<line x1="${M.left}" y1="${y}" x2="${M.left + pw}" y2="${y}" stroke="${m === 1 ? '#ccc' : '#eee'}"/>`);
      if (m === 1) out.push(`<text x="${M.left - 8}" y="${(+y + 4).toFixed(1)}" text-anchor="end">${label(v, 'us')}</text>`);
    }
  }
  out.push(`<rect x="${M.left}" y="${M.top}" width="${pw}" height="${ph}" fill="none" stroke="#888"/>`);
  out.push(`<text x="${M.left + pw / 2}" y="${H - 22}" text-anchor="middle">joints (stepped every frame)</text>`);
  out.push(`<text transform="translate(18 ${M.top + ph / 2}) rotate(-90)" text-anchor="middle">time per step (median)</text>`);
  // 16.7 ms: a whole 60 Hz frame.
  if (log10(16667) <= y1 && log10(16667) >= y0) {
    const y = sy(16667).toFixed(1);
    out.push(`<line x1="${M.left}" y1="${y}" x2="${M.left + pw}" y2="${y}" stroke="#c33" stroke-dasharray="6 4"/>`);
    out.push(`<text x="${M.left + 6}" y="${(+y - 5).toFixed(1)}" fill="#c33">a whole 60 Hz frame (16.7 ms)</text>`);
  }
  series.forEach((s, k) => {
    const p = s.points.filter(([x, y]) => x > 0 && y > 0).sort((a, b) => a[0] - b[0]);
    if (!p.length) return;
    out.push(`<polyline fill="none" stroke="${s.color}" stroke-width="2" points="${p.map(([x, y]) => `${sx(x).toFixed(1)},${sy(y).toFixed(1)}`).join(' ')}"/>`);
    for (const [x, y] of p) out.push(`<circle cx="${sx(x).toFixed(1)}" cy="${sy(y).toFixed(1)}" r="3" fill="${s.color}"/>`);
    const ly = M.top + 14 + 18 * k;
    out.push(`<line x1="${M.left + 12}" y1="${ly - 4}" x2="${M.left + 36}" y2="${ly - 4}" stroke="${s.color}" stroke-width="2"/>`);
    out.push(`<text x="${M.left + 42}" y="${ly}">${esc(s.label)}</text>`);
  });
  if (machine) out.push(`<text x="${W - M.right}" y="${H - 6}" text-anchor="end" fill="#666" font-size="11">${esc(machine)}</text>`);
  out.push('</svg>');
  return `${out.join('\n')}\n`;
}
