// Hand-drawn SVG bar charts of the report's histograms, input beside output.
// Bars are shares (% of all angles, % of vertices) so a remesh that changes the
// face count still compares; each bar's tooltip has the count.

const SVG = 'http://www.w3.org/2000/svg';
const W = 560;
const H = 220;
const M = { left: 44, right: 10, top: 12, bottom: 38 };

function el(name, attrs = {}, text) {
  const e = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  if (text !== undefined) e.textContent = text;
  return e;
}

// bins: [{label, shaded?}], series: [{name, cls, counts: number[]}].
function barChart(figure, { bins, series, xLabel, yLabel }) {
  const svg = el('svg', { viewBox: `0 0 ${W} ${H}`, role: 'img', 'aria-label': `${yLabel} by ${xLabel}` });
  const shares = series.map((s) => {
    const total = s.counts.reduce((a, b) => a + b, 0) || 1;
    return s.counts.map((c) => (100 * c) / total);
  });
  const top = Math.max(1, ...shares.flat());
  const plotW = W - M.left - M.right;
  const plotH = H - M.top - M.bottom;
  const slot = plotW / bins.length;
  const barW = (slot * 0.8) / series.length;
  const y = (v) => M.top + plotH - (v / top) * plotH;

  bins.forEach((b, i) => {
    if (b.shaded) svg.append(el('rect', { class: 'shade', x: M.left + i * slot, y: M.top, width: slot, height: plotH }));
  });
  for (const t of [0, 0.5, 1]) {
    const v = t * top;
    svg.append(el('line', { class: 'grid', x1: M.left, x2: W - M.right, y1: y(v), y2: y(v) }));
    svg.append(el('text', { class: 'tick', x: M.left - 4, y: y(v) + 4, 'text-anchor': 'end' }, `${v.toFixed(v < 10 ? 1 : 0)}%`));
  }
  series.forEach((s, k) => {
    shares[k].forEach((v, i) => {
      const bar = el('rect', { class: `bar ${s.cls}`, x: M.left + i * slot + slot * 0.1 + k * barW, y: y(v), width: barW, height: y(0) - y(v) });
      bar.append(el('title', {}, `${s.name}, ${bins[i].label}: ${s.counts[i]} (${v.toFixed(1)}%)`));
      svg.append(bar);
    });
  });
  const every = Math.ceil(bins.length / 12);
  bins.forEach((b, i) => {
    if (i % every === 0) svg.append(el('text', { class: 'tick', x: M.left + (i + 0.5) * slot, y: H - M.bottom + 14, 'text-anchor': 'middle' }, b.label));
  });
  svg.append(el('text', { class: 'axis', x: M.left + plotW / 2, y: H - 6, 'text-anchor': 'middle' }, xLabel));
  series.forEach((s, k) => {
    const x = W - M.right - 150 + k * 75;
    svg.append(el('rect', { class: `bar ${s.cls}`, x, y: M.top, width: 10, height: 10 }));
    svg.append(el('text', { class: 'tick', x: x + 14, y: M.top + 9 }, s.name));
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
