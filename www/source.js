// tetherdem browser demo, page thread: the replay source: the line that says what the
// page runs (the live preset, or a study recording), the about box's account of it,
// and the links to the other source (the recordings that replay/index.json lists).

import { state } from './state.js';
import { $, link } from './dom.js';

/**
 * The line that says what the page runs: the live preset and how far its landing is
 * from the study's full bed, or the recording and that it is one; with the way to
 * the other.
 */
export function showSource(ready) {
  const el = $('source-note');
  el.textContent = '';
  if (state.replayInfo) {
    $('about-source').textContent = `Study replay: ${ready.label}. The engineering runs' native solver computed every `
      + `one of the ${ready.grainTotal.toLocaleString('en')} grains; the recording keeps ten frames per simulated second, `
      + `with the ${ready.grains.toLocaleString('en')} grains near the surface or ever in motion (positions to 0.25 mm, `
      + 'each written again once it moved 2 mm; the page draws three more frames between two recorded ones, interpolated '
      + 'linearly), and the runs\' samples and events in full, so the plots, marks and '
      + 'metrics are the study\'s own. Scrub the timeline, pause, or change the speed; the Study buttons open the other comparisons\' recordings.';
    el.append(`Study replay: a recording of a ${ready.grainTotal.toLocaleString('en')}-grain native run (${ready.label}); not live: `
      + 'the Study buttons and the tether toggle open its recorded conditions, "Try it live" runs any speeds in your browser.');
  } else {
    const p = livePreset();
    const mm = (p.grain_diameter_m * 1000).toFixed(0);
    $('about-source').textContent = `The live bed: the ${p.name} preset, ${ready.grains.toLocaleString('en')} grains of ${mm} mm `
      + `(the study's are 20 mm, about 162,000), ${ready.groove[2]} m deep in a ${ready.groove[0]} m × ${ready.groove[1]} m groove; `
      + `detectors, tether, materials and gravity as in the study. What the preset changes: ${p.changes} `
      + '(see the calibration report, linked under the caption). The run stops at the study\'s 20 s.';
    el.append(`Live: the ${p.name} preset (${ready.grains.toLocaleString('en')} grains of ${mm} mm), computed in your browser, an approximation: ${p.fidelity}. See `,
      link('the calibration report', 'docs/coarse-graining.html'), '. ');
  }
  offerReplays(el);
}

/** The live preset's description in the contract. */
export function livePreset() {
  return state.contract.presets.find((p) => p.name === state.settings.preset) || state.contract.presets[0];
}

/** Links to the recorded comparisons that `replay/index.json` lists, if any. */
async function offerReplays(el) {
  let list = [];
  try {
    const res = await fetch('replay/index.json');
    if (res.ok) list = (await res.json()).recordings || [];
  } catch { /* no recordings */ }
  const here = state.settings.replay;
  // Replaying, a Study button opens its comparison's recording: only where there is one.
  if (here) {
    for (const b of document.querySelectorAll('.presets button')) {
      const file = `replay/replay_c${b.dataset.comparison}.bin`;
      const there = file === here || list.some((r) => r.file === file);
      b.disabled = !there;
      if (!there) b.title = `No recording of comparison ${b.dataset.comparison} yet`;
    }
  }
  const others = list.filter((r) => r.file !== here);
  if (!others.length) return;
  el.append(here ? ' Other recordings: ' : ' Study replay (full scale, recorded): ');
  others.forEach((r, i) => {
    if (i) el.append(', ');
    el.append(link(r.title, `${location.pathname}?replay=${encodeURIComponent(r.file)}`));
  });
  el.append('.');
}
