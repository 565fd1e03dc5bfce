// Work on a big mesh a slice at a time, the page's main thread handed back
// between slices (input, frames, the viewer's drawing): reading, measuring and
// colouring a 2M-face file take a second or more in all.

const SLICE_MS = 40;
const GRAIN = 16_384;

export function yieldToPage() {
  if (globalThis.scheduler?.yield) return globalThis.scheduler.yield();
  return new Promise((resolve) => setTimeout(resolve, 0));
}

// Runs step(from, to) over [0, count) in pieces of GRAIN, yielding to the page
// whenever SLICE_MS have gone by since it last did.
export async function inSlices(count, step) {
  let started = performance.now();
  for (let from = 0; from < count; from += GRAIN) {
    if (performance.now() - started > SLICE_MS) {
      await yieldToPage();
      started = performance.now();
    }
    step(from, Math.min(from + GRAIN, count));
  }
}
