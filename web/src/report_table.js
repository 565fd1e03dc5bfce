// The report's key numbers, input beside output. Cells carry data-key and
// data-side so they can be found without depending on the layout.

const int = (v) => (Number.isFinite(v) ? v.toLocaleString('en-US') : '–');
const deg = (v) => (Number.isFinite(v) ? `${v.toFixed(2)}°` : '–');

function rows(report) {
  const { input, output } = report;
  const [lo, hi] = output.angle_bound_deg;
  const hausdorff = report.error?.hausdorff_percent_bbox;
  const total = report.timings_ms?.total;
  return [
    ['faces', 'faces', int(input.faces), int(output.faces)],
    ['min_angle', 'min angle', deg(input.min_angle_deg), deg(output.min_angle_deg)],
    ['max_angle', 'max angle', deg(input.max_angle_deg), deg(output.max_angle_deg)],
    ['obtuse', `obtuse (> ${hi}°)`, int(input.obtuse_triangles), int(output.obtuse_triangles)],
    ['below_min', `below θmin (< ${lo}°)`, int(input.triangles_below_min_angle), int(output.triangles_below_min_angle)],
    ['hausdorff', 'Hausdorff distance (% of bbox diagonal)', '', Number.isFinite(hausdorff) ? `${hausdorff.toPrecision(3)}%` : 'not measured'],
    ['time', 'time', '', Number.isFinite(total) ? `${(total / 1000).toFixed(2)} s` : '–'],
  ];
}

export function fillReportTable(table, report) {
  const body = table.tBodies[0];
  body.replaceChildren();
  for (const [key, label, inValue, outValue] of rows(report)) {
    const tr = body.insertRow();
    const th = document.createElement('th');
    th.scope = 'row';
    th.textContent = label;
    tr.append(th);
    for (const [side, value] of [['input', inValue], ['output', outValue]]) {
      const td = tr.insertCell();
      td.dataset.key = key;
      td.dataset.side = side;
      td.textContent = value;
    }
  }
  table.dataset.boundMet = String(report.bound_met);
}

export function clearReportTable(table) {
  table.tBodies[0].replaceChildren();
  delete table.dataset.boundMet;
}
