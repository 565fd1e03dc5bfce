// The form's fields as the query options of POST /v1/jobs (JobOptions).

const $ = (id) => document.getElementById(id);

export function angleBounds() {
  return { min: Number($('min-angle').value), max: Number($('max-angle').value) };
}

export function jobOptions() {
  const options = {
    method: $('method').value,
    min_angle_deg: $('min-angle').value,
    max_angle_deg: $('max-angle').value,
    feature_angle_deg: $('feature-angle').value,
    draco: $('draco').checked ? 'true' : 'false',
  };
  const kind = $('size-kind').value;
  const value = $('size-value').value.trim();
  // An empty size is the server's default (automatic), not an error.
  if (kind !== 'auto' && value !== '') options[kind] = value;
  for (const [k, v] of Object.entries(options)) if (v === '') delete options[k];
  return options;
}

// The server's methods, and per method the angle bounds it supports (GET /readyz):
// the θ fields take the chosen method's range, so the browser flags a value outside it
// before anything is sent, and the range is spelled out beside them.
export function setMethods(methods, angleBounds) {
  const select = $('method');
  if (!methods?.length) return;
  const current = select.value;
  select.replaceChildren(...methods.map((m) => new Option(m, m, false, m === current)));
  const show = () => {
    const b = angleBounds?.[select.value];
    if (!b) return;
    const [minLo, minHi] = b.min_angle_deg;
    const [maxLo, maxHi] = b.max_angle_deg;
    Object.assign($('min-angle'), { min: minLo, max: minHi });
    Object.assign($('max-angle'), { min: maxLo, max: maxHi });
    $('angle-range').textContent =
      `${select.value}: θmin ${minLo}–${minHi}°, θmax ${maxLo}–${maxHi}°` +
      `${b.min_below_max ? ', θmin below θmax' : ''} (${b.why})`;
  };
  select.addEventListener('change', show);
  show();
}

export function wireSizeField() {
  const kind = $('size-kind');
  const update = () => {
    $('size-value-label').hidden = kind.value === 'auto';
    $('size-value').step = kind.value === 'target_faces' ? '1' : 'any';
  };
  kind.addEventListener('change', update);
  update();
}
