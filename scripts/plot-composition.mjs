// Draws the joint errors of a 10-joint rope hit at its top, under coupling 'tree' and 'joint', from
// the CSV files that `build/native/pendula_composition --plot DIR` writes, into
// tests/bench/rope-composition.svg (docs/model.md, "Trees that settle on time").
//   node scripts/plot-composition.mjs DIR
import { readFileSync, writeFileSync } from 'node:fs';

const dir = process.argv[2];
if (!dir) { console.error('usage: node scripts/plot-composition.mjs DIR'); process.exit(2); }
const read = (name) => readFileSync(`${dir}/${name}`, 'utf8').trim().split('\n').map((l) => l.split(',').map(Number));
const panels = [['rope-tree.csv', "coupling 'tree' (default): settled by T = 0.5 s, no gain"],
  ['rope-joint.csv', "coupling 'joint' (ABI 7): the chain resonates"]];
const W = 720, H = 230, M = { l: 56, r: 16, t: 26, b: 34 };
const colour = (j, n) => `hsl(${Math.round(220 - 200 * j / (n - 1))}, 70%, 42%)`;
let svg = `<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H * panels.length}" font-family="sans-serif" font-size="12">\n`;
svg += `<rect width="100%" height="100%" fill="white"/>\n`;
panels.forEach(([file, title], p) => {
  const rows = read(file);
  const n = rows[0].length - 1, tMax = rows.at(-1)[0];
  const yMax = Math.max(...rows.flatMap((r) => r.slice(1).map(Math.abs)));
  const x = (t) => M.l + (W - M.l - M.r) * t / tMax;
  const y = (v) => p * H + M.t + (H - M.t - M.b) * (0.5 - v / (2 * yMax));
  svg += `<text x="${M.l}" y="${p * H + 16}" font-weight="bold">${title}</text>\n`;
  svg += `<line x1="${M.l}" x2="${W - M.r}" y1="${y(0)}" y2="${y(0)}" stroke="#999"/>\n`;
  svg += `<line x1="${x(0.5)}" x2="${x(0.5)}" y1="${y(yMax)}" y2="${y(-yMax)}" stroke="#c00" stroke-dasharray="4 3"/>`;
  svg += `<text x="${x(0.5) + 4}" y="${y(yMax) + 12}" fill="#c00">T</text>\n`;
  for (let k = 0; k <= 6; k++) {
    const t = tMax * k / 6;
    svg += `<text x="${x(t)}" y="${p * H + H - 14}" text-anchor="middle">${t.toFixed(1)} s</text>\n`;
  }
  for (const v of [yMax, 0, -yMax]) svg += `<text x="${M.l - 6}" y="${y(v) + 4}" text-anchor="end">${v.toFixed(3)}</text>\n`;
  for (let j = 0; j < n; j++) {
    const pts = rows.map((r) => `${x(r[0]).toFixed(1)},${y(r[j + 1]).toFixed(1)}`).join(' ');
    svg += `<polyline fill="none" stroke="${colour(j, n)}" stroke-width="1.3" points="${pts}"/>\n`;
  }
  svg += `<text x="${W - M.r}" y="${p * H + 16}" text-anchor="end" fill="#555">error (rad) of joints 0 (blue, hit) to ${n - 1} (red, tip)</text>\n`;
});
svg += '</svg>\n';
writeFileSync('tests/bench/rope-composition.svg', svg);
console.log('wrote tests/bench/rope-composition.svg');
