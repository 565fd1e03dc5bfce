// The page: pick a mesh, submit it as a job, follow it, show both meshes and the report.
import { ApiError, formatOf, getReportText, getResult, serverInfo, setApiKey, submitJob, waitJob } from './api.js';
import { angleChart, valenceChart } from './charts.js';
import { angleBounds, jobOptions, setMethods, wireSizeField } from './form.js';
import { dropUvs } from './appearance.js';
import { loadModel } from './geometry.js';
import { classColours, classifyTriangles, classifyTrianglesInSlices } from './quality.js';
import { clearReportTable, fillReportTable } from './report_table.js';
import { Viewer } from './viewer.js';

const $ = (id) => document.getElementById(id);
const viewer = new Viewer($('canvas'));
// generation: bumped by each pick, so a preview or a job of a file that was
// replaced since does not draw over the new one when it finally answers.
const state = { file: null, input: null, output: null, downloads: {}, generation: 0 };

function showError(err) {
  const box = $('error');
  if (!err) {
    box.hidden = true;
    box.textContent = '';
    return;
  }
  const code = err instanceof ApiError && err.code ? ` (${err.code})` : '';
  const hint = err.code === 'unauthorized' ? ' Enter the key under “API key”.' : '';
  box.textContent = `${err.message}${code}${hint}`;
  box.hidden = false;
}

function setStatus(progress, text) {
  $('progress').value = progress;
  $('stage').textContent = text;
}

function labelOf(side, q) {
  const box = $(`label-${side}`);
  if (!q) {
    box.textContent = '';
    for (const k of ['faces', 'obtuse', 'belowMin']) delete box.dataset[k];
    return;
  }
  box.dataset.faces = q.faces;
  box.dataset.obtuse = q.obtuse;
  box.dataset.belowMin = q.belowMin;
  box.textContent = `${side}: ${q.faces.toLocaleString('en-US')} faces · ${q.obtuse.toLocaleString('en-US')} obtuse · ${q.belowMin.toLocaleString('en-US')} below θmin`;
}

// Classifies and draws one side; bounds are the form's for the input, the job's for the output.
// Resolves to false, drawing nothing, when current() says the page has moved on meanwhile.
async function draw(side, { soup, scene }, bounds, current) {
  const q = await classifyTrianglesInSlices(soup, bounds.min, bounds.max);
  if (!current()) return false;
  state[side] = { soup, bounds, q };
  viewer.show(side, soup, classColours(q.classes), scene);
  labelOf(side, q);
  return true;
}

// The input again under the form's bounds as they are edited: colours only, same geometry.
function reclassifyInput() {
  const input = state.input;
  if (!input) return;
  const bounds = angleBounds();
  if (!Number.isFinite(bounds.min) || !Number.isFinite(bounds.max)) return;
  input.q = classifyTriangles(input.soup, bounds.min, bounds.max);
  input.bounds = bounds;
  viewer.recolour('input', classColours(input.q.classes));
  labelOf('input', input.q);
}

// bytes: the file's contents (an ArrayBuffer or a string), made a Blob only
// when downloaded: copying a big result into one up front holds the page.
function setDownload(id, bytes, type, name) {
  const button = $(id);
  state.downloads[id] = bytes && { bytes, type, name };
  button.disabled = !bytes;
}

function download(id) {
  const d = state.downloads[id];
  if (!d) return;
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([d.bytes], { type: d.type }));
  a.download = d.name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
}

function resetResult() {
  state.output = null;
  viewer.show('output', null);
  labelOf('output', null);
  clearReportTable($('report'));
  $('angle-chart').replaceChildren();
  $('valence-chart').replaceChildren();
  setDownload('download-mesh', null);
  setDownload('download-report', null);
}

async function pick(file) {
  const generation = ++state.generation;
  showError(null);
  resetResult();
  state.file = null;
  state.input = null;
  $('start').disabled = true;
  $('drop-text').textContent = file.name;
  const format = formatOf(file.name);
  if (!format) {
    showError(new Error(`${file.name}: not a .glb, .gltf or .drc file`));
    return;
  }
  state.file = file;
  $('start').disabled = false;
  setStatus(0, `${file.name}: ${(file.size / 1024).toFixed(0)} KiB, ready to remesh.`);
  try {
    const model = await loadModel(await file.arrayBuffer(), format);
    if (generation !== state.generation) return;
    if (!(await draw('input', model, angleBounds(), () => generation === state.generation))) return;
    viewer.frame('input');
  } catch (err) {
    if (generation !== state.generation) return;
    // The server decides whether the file is usable; the preview is a courtesy.
    viewer.show('input', null);
    labelOf('input', null);
    $('label-input').textContent = `input: no preview (${err.message})`;
  }
}

async function run() {
  if (!state.file) return;
  const generation = state.generation;
  const current = () => generation === state.generation;
  delete document.body.dataset.job;
  showError(null);
  resetResult();
  $('start').disabled = true;
  setApiKey($('api-key').value);
  const name = state.file.name.replace(/\.[^.]+$/, '');
  try {
    setStatus(0, 'Uploading…');
    const submitted = await submitJob(state.file, jobOptions());
    const job = await waitJob(submitted.id, (j) => current() && setStatus(j.progress, `${j.status}: ${j.stage} (${Math.round(j.progress * 100)}%)`));
    if (!current()) return;
    setStatus(1, 'Downloading the result…');
    const [glb, reportText] = await Promise.all([getResult(job), getReportText(job)]);
    if (!current()) return;
    const report = JSON.parse(reportText);
    setDownload('download-mesh', glb, 'model/gltf-binary', `${name}.remeshed.glb`);
    setDownload('download-report', reportText, 'application/json', `${name}.report.json`);
    fillReportTable($('report'), report);
    angleChart($('angle-chart'), report);
    valenceChart($('valence-chart'), report);
    const [lo, hi] = report.output.angle_bound_deg;
    const model = await loadModel(glb, 'glb');
    if (!current()) return;
    if (!(await draw('output', model, { min: lo, max: hi }, current))) return;
    if (!state.input) viewer.frame('output');
    setStatus(1, `Done: ${report.output.faces.toLocaleString('en-US')} faces, bound ${report.bound_met ? 'met' : 'not met'}.`);
    document.body.dataset.job = 'succeeded';
  } catch (err) {
    if (!current()) return;
    setStatus(0, 'Failed.');
    showError(err);
    document.body.dataset.job = 'failed';
  } finally {
    $('start').disabled = !state.file;
  }
}

function wire() {
  const drop = $('drop');
  $('file').addEventListener('change', (e) => e.target.files[0] && pick(e.target.files[0]));
  drop.addEventListener('dragover', (e) => {
    e.preventDefault();
    drop.classList.add('over');
  });
  drop.addEventListener('dragleave', () => drop.classList.remove('over'));
  drop.addEventListener('drop', (e) => {
    e.preventDefault();
    drop.classList.remove('over');
    if (e.dataTransfer.files[0]) pick(e.dataTransfer.files[0]);
  });
  $('job-form').addEventListener('submit', (e) => {
    e.preventDefault();
    run();
  });
  for (const id of ['min-angle', 'max-angle']) {
    $(id).addEventListener('input', reclassifyInput);
  }
  $('view-mode').addEventListener('change', (e) => {
    viewer.setMode(e.target.value);
    $('label-input').hidden = e.target.value === 'output';
    $('label-output').hidden = e.target.value === 'input';
  });
  $('shading').addEventListener('change', (e) => {
    const material = e.target.value === 'material';
    viewer.setShading(e.target.value);
    // The angle classes' legend and wireframe belong to the angle colouring.
    $('wireframe').disabled = material;
    $('legend').hidden = material;
  });
  $('wireframe').addEventListener('change', (e) => viewer.setWireframe(e.target.checked));
  $('download-mesh').addEventListener('click', () => download('download-mesh'));
  $('download-report').addEventListener('click', () => download('download-report'));
  wireSizeField();
}

// TEST ONLY: hooks for the page test, on a page opened with ?debug and never otherwise.
function debugHooks() {
  if (!new URLSearchParams(window.location.search).has('debug')) return;
  window.__nonobtuseDebug = {
    // Removes the UVs of one side's material view; returns how many UV sets went.
    dropUvs(side) {
      const scene = viewer.materialScene(side);
      const dropped = scene ? dropUvs(scene) : 0;
      viewer.render();
      return dropped;
    },
  };
}

wire();
debugHooks();
serverInfo().then((info) => setMethods(info?.methods, info?.angle_bounds));
