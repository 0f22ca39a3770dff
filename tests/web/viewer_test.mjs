// The viewer page in headless Chromium (Debian's, driven by playwright-core), as a person would
// see it: the page loads from file:// with no console error, page error or network request; the
// face is on screen; the mouth region differs between a rest frame and an open vowel; the audio
// lasts as long as the animation (within one frame); play, scrub and speed work and keep the face
// on the audio clock. Screenshots (PNG) go to --screenshots.
//   node viewer_test.mjs PAGE.html --rest 0.2 --open 1.0 --screenshots DIR
//   node viewer_test.mjs PAGE.html --phones SAY.TextGrid --screenshots DIR --prefix say
// With --phones (a TextGrid whose first tier is the phones, as `say --also textgrid` writes it):
// rest is the middle of the first pause, open the middle of the longest open vowel.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { parseArgs } from 'node:util';
import { requirePackage, skip } from './harness.mjs';
import { decodePng } from './png.mjs';

const { values, positionals } = parseArgs({
  allowPositionals: true,
  options: {
    rest: { type: 'string', default: '0' },
    open: { type: 'string' },
    phones: { type: 'string' },
    prefix: { type: 'string', default: 'viewer' },
    screenshots: { type: 'string' },
    width: { type: 'string', default: '960' },
    height: { type: 'string', default: '720' },
  },
});
if (positionals.length !== 1 || (values.open === undefined) === (values.phones === undefined) || !values.screenshots) {
  console.error('usage: node viewer_test.mjs PAGE.html (--rest T --open T | --phones F.TextGrid) --screenshots DIR');
  process.exit(2);
}
const page_file = path.resolve(positionals[0]);

/** Rest (first pause) and open-vowel (longest aa ae ah aw ay) times from a TextGrid's first tier. */
function timesFromPhones(file) {
  const text = fs.readFileSync(file, 'utf8');
  const tier = text.split(/item \[\d+\]:/)[1] ?? '';
  const intervals = [...tier.matchAll(/xmin = ([\d.e+-]+)\s*\n\s*xmax = ([\d.e+-]+)\s*\n\s*text = "([^"]*)"/g)]
    .map((m) => ({ start: Number(m[1]), end: Number(m[2]), phone: m[3] }));
  const pause = intervals.find((i) => i.phone === 'pau');
  const open = intervals.filter((i) => ['aa', 'ae', 'ah', 'aw', 'ay', 'a', 'a:'].includes(i.phone))
    .sort((a, b) => (b.end - b.start) - (a.end - a.start))[0];
  if (!pause || !open) {
    console.error(`FAILED: ${file} has no pause or no open vowel in its first tier`);
    process.exit(1);
  }
  return [(pause.start + pause.end) / 2, (open.start + open.end) / 2];
}
const [restTime, openTime] = values.phones ? timesFromPhones(values.phones) : [Number(values.rest), Number(values.open)];
if (values.phones) console.log(`rest at ${restTime.toFixed(3)} s, open vowel at ${openTime.toFixed(3)} s (${values.phones})`);
const viewport = { width: Number(values.width), height: Number(values.height) };
const chromiumPath = process.env.VIAFACE_CHROMIUM || '/usr/bin/chromium';
if (!fs.existsSync(chromiumPath)) skip(`no Chromium at ${chromiumPath} (Debian package chromium; tools/test.sh installs it)`);
if (!fs.existsSync(page_file)) {
  console.error(`FAILED: no page at ${page_file}`);
  process.exit(1);
}
const { chromium } = requirePackage('playwright-core');

let passed = 0, failed = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  ok ? ++passed : ++failed;
}

// The flags that keep Chromium off the (closed) network; a fresh profile every run.
const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'viaface-chromium-'));
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath: chromiumPath,
  headless: true,
  viewport,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync',
         // WebGL without a GPU: SwiftShader, which Chromium asks for by name since 2025.
         '--enable-unsafe-swiftshader'],
});
try {
  const page = context.pages()[0] ?? await context.newPage();
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console error: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  // Self-contained: the page itself is the one file read; data: and blob: URLs are its own bytes.
  const pageHref = pathToFileURL(page_file).href;
  page.on('request', (r) => {
    const href = r.url().replace(/#.*/, '');
    if (href !== pageHref && !/^(data|blob):/.test(href)) problems.push(`request for ${r.url()}`);
  });

  const url = `${pageHref}#t=${restTime}&paused`;
  const loadStart = performance.now();
  await page.goto(url, { waitUntil: 'load' });
  const info = await page.evaluate(async () => {
    const v = await window.viafaceViewer.ready;
    return { duration: v.duration, frame: v.frameDuration, audioDuration: v.audio.duration,
             currentTime: v.audio.currentTime, paused: v.audio.paused, morphs: v.morphTargetCount,
             background: v.background, face: v.faceScreenBox(), mouth: v.morphScreenBox(), view: v.view };
  });
  const loadMs = performance.now() - loadStart;
  console.log(`page ${path.basename(page_file)} (${fs.statSync(page_file).size} bytes) ready in ${loadMs.toFixed(0)} ms; ` +
              `animation ${info.duration.toFixed(3)} s at ${(1 / info.frame).toFixed(2)} fps, audio ` +
              `${info.audioDuration.toFixed(3)} s, ${info.morphs} morph targets`);
  check(info.morphs > 0, `the face has morph targets (${info.morphs})`);
  check(info.frame > 0 && Math.abs(info.audioDuration - info.duration) <= info.frame + 1e-6,
        `audio.duration ${info.audioDuration.toFixed(4)} s = animation ${info.duration.toFixed(4)} s within one frame (${info.frame.toFixed(4)} s)`);
  check(Math.abs(info.currentTime - restTime) < 1e-3 && info.paused, `#t=${restTime}&paused shows that time, paused`);
  await page.evaluate((t) => { window.location.hash = `#t=${t}&paused`; }, openTime);
  const followed = await page.waitForFunction((t) => Math.abs(window.viafaceViewer.shownTime() - t) < 1e-3, openTime,
                                              { timeout: 10000 }).then(() => true, () => false);
  check(followed, `a new hash #t=${openTime} moves the face there`);

  fs.mkdirSync(values.screenshots, { recursive: true });
  const shoot = async (t, name) => {
    const shown = await page.evaluate((time) => window.viafaceViewer.seek(time), t);
    const file = path.join(values.screenshots, name);
    const png = await page.screenshot({ path: file });
    console.log(`screenshot ${file} at t = ${shown.toFixed(3)} s`);
    return decodePng(png);
  };
  const rest = await shoot(restTime, `${values.prefix}-rest.png`);
  const open = await shoot(openTime, `${values.prefix}-open.png`);

  checkFaceOnScreen(rest, info.face, info.background);
  if (info.view.fromExtras) {
    // The glb's head view (viaface's head framing): chin to crown or hair fills 85–90 % of the height.
    const fill = (info.face.y1 - info.face.y0) / rest.height;
    check(fill > 0.75 && fill < 0.98, `framed by the glb's head view, the head fills ${(100 * fill).toFixed(0)} % of the view's height (75–98 %)`);
  }
  checkMouthMoves(rest, open, info.mouth);
  await checkControls(page, info.duration);
  check(problems.length === 0, `no console error, page error or request for another file${problems.length ? ':\n  ' + problems.join('\n  ') : ''}`);
} finally {
  await context.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);

/** Pixels of image inside box (CSS px = image px at scale 1), clipped, as [r, g, b] lists. */
function* pixelsIn(image, box) {
  const x0 = Math.max(0, Math.floor(box.x0)), x1 = Math.min(image.width, Math.ceil(box.x1));
  const y0 = Math.max(0, Math.floor(box.y0)), y1 = Math.min(image.height, Math.ceil(box.y1));
  for (let y = y0; y < y1; ++y) {
    for (let x = x0; x < x1; ++x) yield (y * image.width + x) * 4;
  }
}

function hexToRgb(hex) {
  const n = parseInt(hex.slice(1), 16);
  return [n >> 16, (n >> 8) & 255, n & 255];
}

/** The face's screen box is inside the view, near its centre, and mostly not background. */
function checkFaceOnScreen(image, face, background) {
  const inside = face.x0 >= 0 && face.y0 >= 0 && face.x1 <= image.width && face.y1 <= image.height;
  check(inside, `the face (box ${fmtBox(face)}) is inside the ${image.width}×${image.height} view`);
  const cx = (face.x0 + face.x1) / 2 / image.width, cy = (face.y0 + face.y1) / 2 / image.height;
  check(Math.abs(cx - 0.5) < 0.1 && Math.abs(cy - 0.5) < 0.1, `the face is centred (centre at ${cx.toFixed(2)}, ${cy.toFixed(2)} of the view)`);
  const bg = hexToRgb(background);
  let total = 0, face_pixels = 0;
  for (const i of pixelsIn(image, face)) {
    ++total;
    if (Math.max(...[0, 1, 2].map((k) => Math.abs(image.rgba[i + k] - bg[k]))) > 12) ++face_pixels;
  }
  // An ellipse fills π/4 of its box; a face mask about as much.
  check(total > 0 && face_pixels / total > 0.5, `${(100 * face_pixels / Math.max(total, 1)).toFixed(0)} % of the face box is not background (> 50 %)`);
  const corner = Array.from(image.rgba.subarray(0, 3));
  check(corner.every((c, k) => Math.abs(c - bg[k]) <= 2), `the view's corner is background (${corner} vs ${bg})`);
}

/** Between the rest frame and the open vowel, the pixels where the morphs move most change. */
function checkMouthMoves(rest, open, mouth) {
  const grow = 0.25 * Math.max(mouth.x1 - mouth.x0, mouth.y1 - mouth.y0);
  const box = { x0: mouth.x0 - grow, y0: mouth.y0 - grow, x1: mouth.x1 + grow, y1: mouth.y1 + grow };
  let total = 0, changed = 0, sum = 0;
  for (const i of pixelsIn(rest, box)) {
    const d = Math.max(...[0, 1, 2].map((k) => Math.abs(rest.rgba[i + k] - open.rgba[i + k])));
    ++total;
    sum += d;
    if (d > 24) ++changed;
  }
  check(total > 0 && changed / total > 0.05,
        `mouth region ${fmtBox(box)}: ${(100 * changed / Math.max(total, 1)).toFixed(1)} % of pixels differ by > 24 levels (> 5 %), mean difference ${(sum / Math.max(total, 1)).toFixed(1)}`);
}

/** What the face shows against the clip: the time of the last frame drawn, the audio's time now,
 *  and the largest difference between the meshes' morph weights and the clip's at that time. */
function sampleSync(page) {
  return page.evaluate(() => {
    const v = window.viafaceViewer, { clip, scene } = v.three;
    const t = v.shownTime(), audioTime = v.audio.currentTime;
    let worst = 0, tracks = 0;
    for (const track of clip.tracks) {
      if (!track.name.endsWith('.morphTargetInfluences')) continue;
      const name = track.name.slice(0, -'.morphTargetInfluences'.length);
      const mesh = scene.getObjectByName(name) ?? scene.getObjectByProperty('uuid', name);
      const expected = track.createInterpolant().evaluate(t);
      mesh.morphTargetInfluences.forEach((w, k) => { worst = Math.max(worst, Math.abs(w - expected[k])); });
      ++tracks;
    }
    return { t, audioTime, worst, tracks };
  });
}

/** Play (a click, as a person), speed, pause and scrub through the control bar; meanwhile the
 *  face shows the clip at the audio's time. */
async function checkControls(page, duration) {
  const play = page.locator('.viaface-play');
  check(await play.isVisible(), 'the play button is visible');
  await page.evaluate(() => window.viafaceViewer.seek(0));
  // At half speed, so that on a loaded machine (frames drawn a few times a second, each sample
  // slow to take) the four samples still fall inside the clip.
  await page.locator('.viaface-speed').selectOption('0.5');
  await play.click();
  const samples = [];
  for (let i = 0; i < 4; ++i) {
    await page.waitForTimeout(200);
    samples.push(await sampleSync(page));
  }
  const last = samples[samples.length - 1];
  // Playing, or (on a loaded machine, where the samples take longer than the clip) played to the end.
  const state = await page.evaluate(() => ({ paused: window.viafaceViewer.audio.paused, ended: window.viafaceViewer.audio.ended }));
  check((!state.paused || state.ended) && last.audioTime > 0.3,
        `a click on play plays the audio (at ${last.audioTime.toFixed(3)} s after ~0.8 s at half speed${state.ended ? ', ended' : ''})`);
  check(samples.every((s, i) => s.tracks > 0 && s.worst < 1e-3 && (i === 0 || s.t > samples[i - 1].t)),
        `while playing, the face's morph weights are the clip's at the audio time of each frame drawn (worst ${Math.max(...samples.map((s) => s.worst)).toExponential(1)}, times ${samples.map((s) => s.t.toFixed(3)).join(', ')} s)`);
  // Frames are drawn at the display's rate (here SwiftShader's, a few per second under load).
  const behind = Math.max(...samples.map((s) => s.audioTime - s.t));
  check(samples.every((s) => s.audioTime - s.t >= -1e-3) && behind < 0.5,
        `the face is never ahead of the audio, at most ${(1000 * behind).toFixed(0)} ms (one drawn frame) behind`);

  await page.locator('.viaface-speed').selectOption('2');
  const rate = await page.evaluate(() => [window.viafaceViewer.audio.playbackRate, window.viafaceViewer.audio.preservesPitch]);
  check(rate[0] === 2 && rate[1] === true, `the speed control sets playbackRate ${rate[0]} with preservesPitch ${rate[1]}`);
  await page.waitForFunction(() => window.viafaceViewer.audio.ended, null, { timeout: 10000 });
  const end = await sampleSync(page);
  check(Math.abs(end.t - duration) < 1e-3 && end.worst < 1e-3, `at the end the face holds the last frame (${end.t.toFixed(3)} s)`);

  await page.locator('.viaface-scrub').fill('1.5');
  await page.evaluate(() => window.viafaceViewer.seek(window.viafaceViewer.audio.currentTime));
  const scrubbed = await sampleSync(page);
  check(Math.abs(scrubbed.audioTime - 1.5) < 0.01 && Math.abs(scrubbed.t - 1.5) < 0.01 && scrubbed.worst < 1e-3,
        `after the end, the scrub slider moves audio and face back to 1.5 s (audio ${scrubbed.audioTime.toFixed(3)}, face ${scrubbed.t.toFixed(3)}, morph weights off the clip's by ${scrubbed.worst.toFixed(3)})`);
  // From the start at a quarter speed, so that a loaded machine cannot reach the end between the
  // two clicks (a 2 s clip then lasts 8 s).
  await page.locator('.viaface-speed').selectOption('0.25');
  await page.evaluate(() => window.viafaceViewer.seek(0));
  await play.click();
  const started = await page.evaluate(() => !window.viafaceViewer.audio.paused);
  await play.click();
  const stopped = await page.evaluate(() => window.viafaceViewer.audio.paused && !window.viafaceViewer.audio.ended);
  check(started && stopped, 'the button plays, then pauses');
}

function fmtBox(b) {
  return `(${b.x0.toFixed(0)}, ${b.y0.toFixed(0)})–(${b.x1.toFixed(0)}, ${b.y1.toFixed(0)})`;
}
