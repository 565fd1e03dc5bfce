// Hand-drawn SVG bar charts of the report's histograms, input beside output.
// Bars are shares (% of all angles, % of vertices) so a remesh that changes the
// face count still compares; each bar's tooltip has the count.

const SVG = 'http://www.w3.org/2000/svg';
const W = 560;
const H = 220;
const M = { left: 44, right: 10, top: 26, bottom: 38 };

function el(name, attrs = {}, text) {
  const e = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  if (text !== undefined) e.textContent = text;
  return e;
}

// A round step for about `n` grid lines up to `top`: 1, 2 or 5 times a power of ten.
function niceStep(top, n = 4) {
  const raw = top / n;
  const p = 10 ** Math.floor(Math.log10(raw));
  return [1, 2, 5, 10].map((m) => m * p).find((s) => s >= raw);
}

// bins: [{label, shaded?}], series: [{name, cls, counts: number[]}]; with
// edges, bins[i].label names the left edge of bin i (and endLabel the right end).
function barChart(figure, { bins, series, xLabel, yLabel, edges = false, endLabel }) {
  const svg = el('svg', { viewBox: `0 0 ${W} ${H}`, role: 'img', 'aria-label': `${yLabel} by ${xLabel}` });
  const shares = series.map((s) => {
    const total = s.counts.reduce((a, b) => a + b, 0) || 1;
    return s.counts.map((c) => (100 * c) / total);
  });
  const step = niceStep(Math.max(1, ...shares.flat()));
  const top = step * Math.ceil(Math.max(1, ...shares.flat()) / step);
  const plotW = W - M.left - M.right;
  const plotH = H - M.top - M.bottom;
  const slot = plotW / bins.length;
  const barW = (slot * 0.8) / series.length;
  const y = (v) => M.top + plotH - (v / top) * plotH;

  bins.forEach((b, i) => {
    if (b.shaded) svg.append(el('rect', { class: 'shade', x: M.left + i * slot, y: M.top, width: slot, height: plotH }));
  });
  for (let v = 0; v <= top + step / 2; v += step) {
    svg.append(el('line', { class: 'grid', x1: M.left, x2: W - M.right, y1: y(v), y2: y(v) }));
    svg.append(el('text', { class: 'tick', x: M.left - 4, y: y(v) + 4, 'text-anchor': 'end' }, `${+v.toFixed(3)}%`));
  }
  series.forEach((s, k) => {
    shares[k].forEach((v, i) => {
      const bar = el('rect', { class: `bar ${s.cls}`, x: M.left + i * slot + slot * 0.1 + k * barW, y: y(v), width: barW, height: y(0) - y(v) });
      bar.append(el('title', {}, `${s.name}, ${bins[i].label}: ${s.counts[i]} (${v.toFixed(1)}%)`));
      svg.append(bar);
    });
  });
  const every = Math.ceil(bins.length / 12);
  const labels = edges ? [...bins.map((b) => b.label), endLabel] : bins.map((b) => b.label);
  labels.forEach((label, i) => {
    const x = M.left + (i + (edges ? 0 : 0.5)) * slot;
    if (i % every === 0) svg.append(el('text', { class: 'tick', x, y: H - M.bottom + 14, 'text-anchor': 'middle' }, label));
  });
  svg.append(el('text', { class: 'axis', x: M.left + plotW / 2, y: H - 6, 'text-anchor': 'middle' }, xLabel));
  series.forEach((s, k) => {
    const x = W - M.right - 150 + k * 75;
    svg.append(el('rect', { class: `bar ${s.cls}`, x, y: 4, width: 10, height: 10 }));
    svg.append(el('text', { class: 'tick', x: x + 14, y: 13 }, s.name));
  });
  figure.replaceChildren(svg);
}

export function angleChart(figure, report) {
  const [lo, hi] = report.output.angle_bound_deg;
  const bins = report.input.angle_histogram.map((b) => ({ label: `${b.from_deg}`, shaded: b.to_deg <= lo || b.from_deg >= hi }));
  barChart(figure, {
    bins,
    series: [
      { name: 'input', cls: 'input', counts: report.input.angle_histogram.map((b) => b.count) },
      { name: 'output', cls: 'output', counts: report.output.angle_histogram.map((b) => b.count) },
    ],
    xLabel: `corner angle (°), shaded outside [${lo}°, ${hi}°]`,
    yLabel: 'share of angles',
    edges: true,
    endLabel: `${report.input.angle_histogram.at(-1).to_deg}`,
  });
}

export function valenceChart(figure, report) {
  const keys = [...new Set([...Object.keys(report.input.valence_histogram), ...Object.keys(report.output.valence_histogram)])]
    .map(Number)
    .sort((a, b) => a - b);
  const counts = (h) => keys.map((k) => h[k] ?? 0);
  barChart(figure, {
    bins: keys.map((k) => ({ label: `${k}` })),
    series: [
      { name: 'input', cls: 'input', counts: counts(report.input.valence_histogram) },
      { name: 'output', cls: 'output', counts: counts(report.output.valence_histogram) },
    ],
    xLabel: 'vertex valence',
    yLabel: 'share of vertices',
  });
}
