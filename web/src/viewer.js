// viaface's browser viewer: plays a glb's animation (morph weights, head rotation and translation)
// locked to a WAV in an <audio> element, in a page that `--also web` writes with everything inline
// (render/web_viewer.h): the glb and the WAV as base64 in <script type="application/octet-stream">
// elements #viaface-glb and #viaface-wav. Bundled by web/build.mjs into one classic script, so the
// page opens from file:// with no server and no module loading.
//
// The audio clock is the master: every frame the mixer is set to audio.currentTime, so face and
// sound cannot drift apart whatever the speed, a scrub or a stalled decoder does.
//
// URL hash: #t=1.25 shows that time; &play starts playing (if the browser lets a page play sound
// without a click). Tests read window.viafaceViewer (see the end of this file).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const kBackground = 0x23262b;
const kSpeeds = [0.25, 0.5, 0.75, 1, 1.25, 1.5, 2];

/** The bytes of a base64 <script> element's text. */
function decodeBase64Element(id) {
  const element = document.getElementById(id);
  if (!element) throw new Error(`the page has no #${id} element`);
  const text = atob(element.textContent.replace(/\s+/g, ''));
  const bytes = new Uint8Array(text.length);
  for (let i = 0; i < text.length; ++i) bytes[i] = text.charCodeAt(i);
  return bytes;
}

/** { t: seconds or null, play: bool } from a hash like "#t=1.25&paused". */
function parseHash(hash) {
  const params = new URLSearchParams(hash.replace(/^#/, ''));
  const t = params.has('t') ? Number(params.get('t')) : null;
  return { t: Number.isFinite(t) ? t : null, play: params.has('play') && !params.has('paused') };
}

function formatTime(s) {
  return `${s.toFixed(2)} s`;
}

const kStyle = `
html, body { margin: 0; height: 100%; overflow: hidden; background: #23262b; }
body { font: 13px/1.2 system-ui, sans-serif; color: #e8e8e8; }
canvas.viaface-view { display: block; width: 100vw; height: 100vh; }
.viaface-title { position: fixed; top: 10px; left: 14px; opacity: 0.55; letter-spacing: 0.02em; }
.viaface-bar { position: fixed; left: 50%; bottom: 14px; transform: translateX(-50%);
  width: min(640px, calc(100vw - 28px)); box-sizing: border-box; display: flex; gap: 10px;
  align-items: center; padding: 6px 12px; border-radius: 8px; background: rgba(20, 22, 26, 0.62);
  backdrop-filter: blur(6px); opacity: 0.8; transition: opacity 0.2s; }
.viaface-bar:hover, .viaface-bar:focus-within { opacity: 1; }
.viaface-bar button { width: 30px; height: 26px; border: 0; border-radius: 5px; padding: 0;
  background: rgba(255, 255, 255, 0.12); color: inherit; font-size: 13px; cursor: pointer; }
.viaface-bar button:hover { background: rgba(255, 255, 255, 0.22); }
.viaface-bar input[type=range] { flex: 1; accent-color: #8fb4d9; min-width: 60px; }
.viaface-bar select { background: rgba(255, 255, 255, 0.12); color: inherit; border: 0;
  border-radius: 5px; padding: 3px 2px; font: inherit; }
.viaface-bar option { color: #000; }
.viaface-time { font-variant-numeric: tabular-nums; white-space: nowrap; opacity: 0.85; }
.viaface-error { position: fixed; inset: 30% 10% auto; padding: 16px; border-radius: 8px;
  background: #5a1f1f; white-space: pre-wrap; }
`;

/** The control bar: play/pause, scrub slider, time, speed. Returns its elements. */
function makeControls(title) {
  const style = document.createElement('style');
  style.textContent = kStyle;
  document.head.appendChild(style);
  if (title) {
    const label = document.createElement('div');
    label.className = 'viaface-title';
    label.textContent = title;
    document.body.appendChild(label);
  }
  const bar = document.createElement('div');
  bar.className = 'viaface-bar';
  bar.innerHTML = `
    <button type="button" class="viaface-play" title="Play (space)" aria-label="Play">&#9654;</button>
    <input type="range" class="viaface-scrub" min="0" max="1" step="0.001" value="0" aria-label="Time">
    <span class="viaface-time">0.00 s</span>
    <select class="viaface-speed" title="Speed" aria-label="Speed">
      ${kSpeeds.map((s) => `<option value="${s}"${s === 1 ? ' selected' : ''}>${s}&times;</option>`).join('')}
    </select>`;
  document.body.appendChild(bar);
  return {
    play: bar.querySelector('.viaface-play'),
    scrub: bar.querySelector('.viaface-scrub'),
    time: bar.querySelector('.viaface-time'),
    speed: bar.querySelector('.viaface-speed'),
  };
}

/** Three soft lights around the face (key, fill, rim) and a dim sky/ground fill, sized to it. */
function addLights(scene, center, radius) {
  scene.add(new THREE.HemisphereLight(0xf4f1ee, 0x3a3d44, 0.9));
  const place = (light, x, y, z) => {
    light.position.set(center.x + x * radius, center.y + y * radius, center.z + z * radius);
    light.target.position.copy(center);
    scene.add(light, light.target);
  };
  place(new THREE.DirectionalLight(0xfff0e0, 2.0), -2.0, 1.6, 3.0);  // key: camera left, above
  place(new THREE.DirectionalLight(0xdde6ff, 0.7), 2.5, 0.3, 2.0);   // fill: right, level
  place(new THREE.DirectionalLight(0xffffff, 1.4), 0.5, 2.0, -3.0);  // rim: behind, above
}

/** The glb's head view, or null: scene extras view_centre [x, y, z], view_height, view_width
 *  (metres), view_fov_deg and head_box [x0, y0, z0, x1, y1, z1] (metres), which three.js puts in
 *  gltf.scene.userData. viaface writes its movie's head framing there: seen with that field of
 *  view from the distance where view_height fills the height, the head fills 85–90 % of it. */
function headViewOf(extras) {
  const c = extras?.view_centre, height = Number(extras?.view_height), width = Number(extras?.view_width);
  if (!Array.isArray(c) || c.length !== 3 || !c.every(Number.isFinite) || !(height > 0)) return null;
  const fov = Number(extras.view_fov_deg), b = extras.head_box;
  const head = Array.isArray(b) && b.length === 6 && b.every(Number.isFinite)
    ? new THREE.Box3(new THREE.Vector3(b[0], b[1], b[2]), new THREE.Vector3(b[3], b[4], b[5])) : null;
  return { centre: new THREE.Vector3(c[0], c[1], c[2]), height, width: width > 0 ? width : 0,
           fov: fov > 0 && fov < 120 ? fov : null, front: 0, head, fromExtras: true };
}

/** The view the camera frames: the glb's head view when it has one (a bust's cut edge then stays
 *  below the frame), else the bounding box's height (/ 0.8, a margin), width and centre. */
function viewOf(root) {
  const head = headViewOf(root.userData);
  if (head) return head;
  const box = new THREE.Box3().setFromObject(root);
  const size = box.getSize(new THREE.Vector3());
  const centre = box.getCenter(new THREE.Vector3());
  // The box's front face is size.z / 2 nearer the camera than its centre: framed at its depth.
  return { centre, height: size.y / 0.8, width: size.x / 0.8, fov: null, front: size.z / 2, head: null, fromExtras: false };
}

/** Camera on +z (glTF's front) looking at the view's centre, at the distance where its height
 *  (or its width, in a tall window) fills the view; the orbit turns about that centre. */
function frameCamera(camera, controls, view) {
  if (view.fov) camera.fov = view.fov;
  const fov = THREE.MathUtils.degToRad(camera.fov);
  const fit = Math.max(view.height, view.width / camera.aspect, 1e-6);
  const distance = fit / 2 / Math.tan(fov / 2) + view.front;
  const radius = Math.max(view.height, view.width) / 2;
  camera.position.set(view.centre.x, view.centre.y, view.centre.z + distance);
  camera.near = distance / 100;
  camera.far = distance * 100;
  camera.updateProjectionMatrix();
  controls.target.copy(view.centre);
  controls.minDistance = radius * 0.5;
  controls.maxDistance = distance * 6;
  controls.update();
  return { center: view.centre.clone(), radius };
}

/** Whether a world point is part of the head: inside the head view's head box, or anywhere
 *  when the glb has none. */
function inHead(view, p) {
  return !view.head || view.head.containsPoint(p);
}

/** The smallest time step among the clip's tracks: one frame of the movie. */
function frameDurationOf(clip) {
  let step = Infinity;
  for (const track of clip.tracks) {
    for (let i = 1; i < track.times.length; ++i) step = Math.min(step, track.times[i] - track.times[i - 1]);
  }
  return Number.isFinite(step) ? step : 0;
}

/** Screen box {x0, y0, x1, y1} in CSS pixels of the meshes' vertices (at their rest shape) that
 *  `keep(mesh, i, world)` selects (world: the vertex in world space). */
function screenBoxOf(root, camera, canvas, keep) {
  const box = { x0: Infinity, y0: Infinity, x1: -Infinity, y1: -Infinity };
  const p = new THREE.Vector3();
  root.updateMatrixWorld(true);
  root.traverse((mesh) => {
    if (!mesh.isMesh) return;
    const position = mesh.geometry.attributes.position;
    for (let i = 0; i < position.count; ++i) {
      p.fromBufferAttribute(position, i).applyMatrix4(mesh.matrixWorld);
      if (!keep(mesh, i, p)) continue;
      p.project(camera);
      const x = (p.x + 1) / 2 * canvas.clientWidth, y = (1 - p.y) / 2 * canvas.clientHeight;
      box.x0 = Math.min(box.x0, x); box.x1 = Math.max(box.x1, x);
      box.y0 = Math.min(box.y0, y); box.y1 = Math.max(box.y1, y);
    }
  });
  return box;
}

/** The screen box of the vertices that the morph targets move most (over half the largest
 *  displacement of any vertex in any target): for a face, the mouth and jaw. */
function morphScreenBox(root, camera, canvas) {
  const reach = new Map();  // mesh -> per-vertex largest displacement
  let largest = 0;
  root.traverse((mesh) => {
    const targets = mesh.isMesh && mesh.geometry.morphAttributes.position;
    if (!targets || targets.length === 0) return;
    const d = new Float32Array(mesh.geometry.attributes.position.count);
    const v = new THREE.Vector3();
    for (const target of targets) {
      for (let i = 0; i < d.length; ++i) d[i] = Math.max(d[i], v.fromBufferAttribute(target, i).length());
    }
    reach.set(mesh, d);
    largest = Math.max(largest, ...d);
  });
  return screenBoxOf(root, camera, canvas, (mesh, i) => reach.has(mesh) && reach.get(mesh)[i] > 0.5 * largest);
}

async function start() {
  const glb = decodeBase64Element('viaface-glb');
  const wav = decodeBase64Element('viaface-wav');
  const ui = makeControls(document.title);

  const audio = new Audio();
  audio.preload = 'auto';
  audio.preservesPitch = true;
  const metadata = new Promise((resolve, reject) => {
    audio.addEventListener('loadedmetadata', resolve, { once: true });
    audio.addEventListener('error', () => reject(new Error('the page\'s WAV could not be decoded')), { once: true });
  });
  audio.src = URL.createObjectURL(new Blob([wav], { type: 'audio/wav' }));

  const renderer = new THREE.WebGLRenderer({ antialias: true });
  renderer.setPixelRatio(window.devicePixelRatio);
  renderer.setSize(window.innerWidth, window.innerHeight, false);
  renderer.outputColorSpace = THREE.SRGBColorSpace;
  renderer.toneMapping = THREE.NeutralToneMapping;
  renderer.domElement.className = 'viaface-view';
  document.body.prepend(renderer.domElement);

  const scene = new THREE.Scene();
  scene.background = new THREE.Color(kBackground);
  const camera = new THREE.PerspectiveCamera(30, window.innerWidth / window.innerHeight, 0.01, 100);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.enableDamping = true;

  const gltf = await new GLTFLoader().parseAsync(glb.buffer, '');
  scene.add(gltf.scene);
  const mixer = new THREE.AnimationMixer(gltf.scene);
  const clip = gltf.animations[0] ?? null;
  const action = clip ? mixer.clipAction(clip) : null;
  if (action) {
    action.setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
  }
  const duration = clip ? clip.duration : 0;

  // Shows the animation at time t (s), clamped to the clip. A finished LoopOnce action pauses
  // itself, so it is woken each time (a scrub back must move the face again).
  let shownTime = 0;
  const show = (t) => {
    shownTime = Math.min(Math.max(t, 0), duration);
    if (action) {
      action.paused = false;
      action.enabled = true;
      mixer.setTime(shownTime);
    }
  };
  show(0);
  const view = viewOf(gltf.scene);
  const { center, radius } = frameCamera(camera, controls, view);
  addLights(scene, center, radius);

  await metadata;
  const total = () => (Number.isFinite(audio.duration) ? Math.max(audio.duration, duration) : duration);
  ui.scrub.max = String(total());

  let scrubbing = false;
  const render = () => {
    show(audio.currentTime);
    if (!scrubbing) ui.scrub.value = String(audio.currentTime);
    ui.time.textContent = formatTime(audio.currentTime);
    controls.update();
    renderer.render(scene, camera);
  };
  renderer.setAnimationLoop(render);

  const setPlaying = (playing) => {
    ui.play.innerHTML = playing ? '&#10074;&#10074;' : '&#9654;';
    ui.play.setAttribute('aria-label', playing ? 'Pause' : 'Play');
    ui.play.title = playing ? 'Pause (space)' : 'Play (space)';
  };
  audio.addEventListener('play', () => setPlaying(true));
  audio.addEventListener('pause', () => setPlaying(false));
  audio.addEventListener('ended', () => setPlaying(false));
  const toggle = () => {
    if (!audio.paused) return audio.pause();
    if (audio.ended || audio.currentTime >= total()) audio.currentTime = 0;
    return audio.play().catch((error) => console.warn(`viaface: cannot play: ${error.message}`));
  };
  ui.play.addEventListener('click', toggle);
  window.addEventListener('keydown', (event) => {
    if (event.code !== 'Space' || event.target instanceof HTMLSelectElement) return;
    event.preventDefault();
    toggle();
  });
  ui.scrub.addEventListener('pointerdown', () => { scrubbing = true; });
  ui.scrub.addEventListener('pointerup', () => { scrubbing = false; });
  ui.scrub.addEventListener('input', () => { audio.currentTime = Number(ui.scrub.value); });
  ui.speed.addEventListener('change', () => { audio.playbackRate = Number(ui.speed.value); });
  window.addEventListener('resize', () => {
    camera.aspect = window.innerWidth / window.innerHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(window.innerWidth, window.innerHeight, false);
  });

  // Resolves once the frame of time t is on screen (the seek done, two frames drawn).
  const seek = async (t) => {
    if (audio.currentTime !== t) {
      const seeked = new Promise((resolve) => audio.addEventListener('seeked', resolve, { once: true }));
      audio.currentTime = t;
      await seeked;
    }
    for (let i = 0; i < 2; ++i) await new Promise((resolve) => requestAnimationFrame(resolve));
    return shownTime;
  };

  const followHash = async () => {
    const hash = parseHash(window.location.hash);
    if (hash.t !== null) await seek(hash.t);
    if (hash.play) toggle();
  };
  window.addEventListener('hashchange', followHash);
  await followHash();
  await seek(audio.currentTime);
  const canvas = renderer.domElement;
  return {
    duration,
    frameDuration: clip ? frameDurationOf(clip) : 0,
    audio,
    seek,
    play: () => audio.play(),
    pause: () => audio.pause(),
    shownTime: () => shownTime,
    background: `#${new THREE.Color(kBackground).getHexString()}`,
    view: { centre: view.centre.toArray(), height: view.height, width: view.width, fov: camera.fov, fromExtras: view.fromExtras },
    faceScreenBox: () => screenBoxOf(gltf.scene, camera, canvas, (mesh, i, p) => inHead(view, p)),
    morphScreenBox: () => morphScreenBox(gltf.scene, camera, canvas),
    morphTargetCount: (() => {
      let n = 0;
      gltf.scene.traverse((o) => { if (o.isMesh) n = Math.max(n, o.morphTargetInfluences?.length ?? 0); });
      return n;
    })(),
    three: { renderer, scene, camera, controls, mixer, clip },
  };
}

function showError(error) {
  const box = document.createElement('div');
  box.className = 'viaface-error';
  box.textContent = `viaface viewer: ${error.message}`;
  document.body.appendChild(box);
  console.error(`viaface viewer: ${error.stack || error.message}`);
}

// window.viafaceViewer.ready resolves to the viewer's handle (also merged into viafaceViewer):
// { duration (s, the animation's), frameDuration (s), audio, seek(t) -> Promise, play(), pause(),
//   shownTime(), background, view { centre, height, width, fov, fromExtras } (what the camera
//   frames: the glb's head view, or its bounding box), faceScreenBox() (of the head's vertices:
//   those in the glb's head_box, or all),
//   morphScreenBox(), morphTargetCount, three }.
const viewer = {};
viewer.ready = new Promise((resolve, reject) => {
  const run = () => start().then((handle) => resolve(Object.assign(viewer, handle)), (error) => {
    showError(error);
    reject(error);
  });
  if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', run, { once: true });
  else run();
});
viewer.ready.catch(() => {});  // reported by showError; the promise stays rejected for tests
window.viafaceViewer = viewer;
