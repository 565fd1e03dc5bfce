// The service's public /v1 API (proto/openapi.yaml), as the page uses it.

export class ApiError extends Error {
  constructor(status, code, message) {
    super(message);
    this.status = status;
    this.code = code;
  }
}

let apiKey = '';
export function setApiKey(key) {
  apiKey = key.trim();
}

function headers(extra = {}) {
  return apiKey ? { Authorization: `Bearer ${apiKey}`, ...extra } : extra;
}

// Every 4xx/5xx of the service has {"error": {code, message}}; anything else
// (a proxy's HTML page, a dropped connection) still becomes a readable ApiError.
async function failure(res) {
  let body;
  try {
    body = await res.json();
  } catch {
    body = null;
  }
  const e = body?.error;
  if (e?.message) return new ApiError(res.status, e.code ?? 'error', e.message);
  return new ApiError(res.status, 'http_error', `the server answered ${res.status} ${res.statusText}`.trim());
}

async function call(url, init = {}) {
  let res;
  try {
    res = await fetch(url, { ...init, headers: headers(init.headers) });
  } catch (err) {
    throw new ApiError(0, 'network_error', `could not reach the server (${err.message})`);
  }
  if (!res.ok) throw await failure(res);
  return res;
}

// GET /readyz: the methods and limits of this server (null while it drains).
export async function serverInfo() {
  try {
    const res = await fetch('/readyz');
    return res.ok ? await res.json() : null;
  } catch {
    return null;
  }
}

const contentTypes = { glb: 'model/gltf-binary', gltf: 'model/gltf+json', drc: 'application/x-draco' };

export function formatOf(fileName) {
  const ext = fileName.toLowerCase().split('.').pop();
  return ext in contentTypes ? ext : null;
}

// POST /v1/jobs with the mesh as the body and the options in the query.
export async function submitJob(file, options) {
  const query = new URLSearchParams(options).toString();
  const type = contentTypes[formatOf(file.name)] ?? 'application/octet-stream';
  const res = await call(`/v1/jobs?${query}`, { method: 'POST', headers: { 'Content-Type': type }, body: file });
  return res.json();
}

export async function getJob(id) {
  return (await call(`/v1/jobs/${encodeURIComponent(id)}`)).json();
}

export async function getResult(job) {
  return (await call(job.links.result)).arrayBuffer();
}

export async function getReportText(job) {
  return (await call(job.links.report)).text();
}

// Polls the job until it is finished, reporting each state; a failed or
// cancelled job is thrown as its error.
export async function waitJob(id, onUpdate, { intervalMs = 250 } = {}) {
  for (;;) {
    const job = await getJob(id);
    onUpdate(job);
    if (job.status === 'succeeded') return job;
    if (job.status === 'failed' || job.status === 'cancelled') {
      throw new ApiError(200, job.error?.code ?? job.status, job.error?.message ?? `the job ${job.status}`);
    }
    await new Promise((resolve) => setTimeout(resolve, intervalMs));
  }
}
