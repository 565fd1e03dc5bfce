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

export function setMethods(methods) {
  const select = $('method');
  if (!methods?.length) return;
  const current = select.value;
  select.replaceChildren(...methods.map((m) => new Option(m, m, false, m === current)));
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
