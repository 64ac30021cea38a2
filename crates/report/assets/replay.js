// tfswalk's replay player: reads the replay document embedded in the page (<script
// id="tfswalk-replay" type="application/json">, format described in crates/report/src/replay.rs)
// and plays it with three.js (the global THREE of three.bundle.js). No network, no build step.
//
// URL fragment options: #t=SECONDS starts paused at that time; #speed=X sets the speed; #empty
// hides the robots (the empty scene, for tests); #lane=I follows lane I with the camera.
(function () {
  'use strict';
  const doc = JSON.parse(document.getElementById('tfswalk-replay').textContent);
  const opts = new URLSearchParams(location.hash.slice(1));

  function decode(b64, Type) {
    const bin = atob(b64);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    return new Type(bytes.buffer);
  }

  THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  document.getElementById('view').appendChild(renderer.domElement);
  const world = new THREE.Scene();
  world.background = new THREE.Color(0xdfe6ee);
  world.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(3, -4, 8);
  world.add(sun);

  const nb = doc.bodies.length;
  const lanes = doc.lanes.map((lane, i) => ({
    ...lane,
    index: i,
    times: decode(lane.times, Float32Array),
    poses: decode(lane.poses, Float32Array),
  }));
  const meshes = doc.meshes.map((m) => {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(decode(m.vertices, Float32Array), 3));
    g.setIndex(new THREE.BufferAttribute(decode(m.faces, Uint32Array), 1));
    g.computeVertexNormals();
    return g;
  });

  function geometry(geom) {
    const s = geom.size;
    switch (geom.type) {
      case 'sphere': return new THREE.SphereGeometry(s[0], 24, 16);
      case 'capsule': return new THREE.CapsuleGeometry(s[0], 2 * s[1], 8, 20).rotateX(Math.PI / 2);
      case 'cylinder': return new THREE.CylinderGeometry(s[0], s[0], 2 * s[1], 24).rotateX(Math.PI / 2);
      case 'ellipsoid': return new THREE.SphereGeometry(1, 24, 16).scale(s[0], s[1], s[2]);
      case 'box': return new THREE.BoxGeometry(2 * s[0], 2 * s[1], 2 * s[2]);
      case 'mesh': return meshes[geom.mesh];
      default: return null;
    }
  }

  // Each lane: a group offset sideways, with one group per body that carries geoms.
  const bounds = new THREE.Box3();
  for (const lane of lanes) {
    lane.group = new THREE.Group();
    lane.group.position.set(lane.offset[0], lane.offset[1], 0);
    lane.bodies = doc.bodies.map(() => {
      const b = new THREE.Group();
      lane.group.add(b);
      return b;
    });
    for (const geom of doc.geoms) {
      const g = geometry(geom);
      if (!g) continue;
      const [r, gr, bl, a] = geom.rgba;
      const mat = new THREE.MeshStandardMaterial({
        color: new THREE.Color(r, gr, bl), roughness: 0.65, metalness: 0.05,
        transparent: a < 1, opacity: a,
      });
      const m = new THREE.Mesh(g, mat);
      m.position.set(geom.pos[0], geom.pos[1], geom.pos[2]);
      m.quaternion.set(geom.quat[1], geom.quat[2], geom.quat[3], geom.quat[0]);
      lane.bodies[geom.body].add(m);
    }
    lane.group.visible = !opts.has('empty');
    world.add(lane.group);
    const frames = lane.times.length;
    for (let f = 0; f < frames; f += Math.max(1, Math.floor(frames / 50))) {
      const k = f * nb * 7;
      bounds.expandByPoint(new THREE.Vector3(
        lane.poses[k] + lane.offset[0], lane.poses[k + 1] + lane.offset[1], 0));
    }
  }

  // The floor: a plane with a metre grid (lines on whole metres) and a fainter 10 cm grid, larger
  // than every path.
  const size = bounds.getSize(new THREE.Vector3());
  const centre = bounds.getCenter(new THREE.Vector3());
  const span = 2 * Math.ceil((Math.max(size.x, size.y) + 8) / 2);
  const floor = new THREE.Mesh(new THREE.PlaneGeometry(span, span),
    new THREE.MeshStandardMaterial({ color: 0xe9e4d8, roughness: 1 }));
  floor.position.set(Math.round(centre.x), Math.round(centre.y), -0.001);
  world.add(floor);
  // Grid lines in pieces `step` long: a software renderer clips a long line that passes behind
  // the camera badly, and short pieces keep every visible one drawn.
  const grid = (cell, colour, z) => {
    const half = span / 2, pts = [];
    const step = Math.max(cell, 1);
    for (let a = -half; a <= half + 1e-9; a += cell) {
      for (let b = -half; b < half - 1e-9; b += step) {
        const e = Math.min(b + step, half);
        pts.push(a, b, 0, a, e, 0, b, a, 0, e, a, 0);
      }
    }
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(pts), 3));
    const lines = new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: colour }));
    lines.position.copy(floor.position).setZ(z);
    world.add(lines);
  };
  if (span <= 200) grid(0.1, 0xd2ccbf, 0.0002);
  grid(1, 0x7d828c, 0.0006);
  const axes = new THREE.AxesHelper(0.5);
  axes.position.set(0, 0, 0.001);
  world.add(axes);

  const extent = Math.max(doc.extent, 0.1);
  const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 500);
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.enableDamping = false;
  const follow = Math.min(lanes.length - 1, Math.max(0, parseInt(opts.get('lane') || '-1', 10)));
  const followAll = !opts.has('lane');
  const laneSpread = lanes.length > 1
    ? Math.abs(lanes[lanes.length - 1].offset[1] - lanes[0].offset[1]) : 0;

  function frameAt(lane, t) {
    const times = lane.times;
    let lo = 0, hi = times.length - 1;
    if (t >= times[hi]) return hi;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (times[mid] <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  function torsoAt(lane, f) {
    const k = f * nb * 7 + doc.torso * 7;
    return [lane.poses[k], lane.poses[k + 1], lane.poses[k + 2]];
  }

  function pose(lane, f) {
    for (let b = 0; b < nb; b++) {
      const k = (f * nb + b) * 7;
      const p = lane.poses;
      lane.bodies[b].position.set(p[k], p[k + 1], p[k + 2]);
      lane.bodies[b].quaternion.set(p[k + 4], p[k + 5], p[k + 6], p[k + 3]);
    }
  }

  function target(t) {
    const sum = new THREE.Vector3();
    const chosen = followAll ? lanes : [lanes[follow]];
    for (const lane of chosen) {
      const p = torsoAt(lane, frameAt(lane, t));
      sum.add(new THREE.Vector3(p[0] + lane.offset[0], p[1] + lane.offset[1], p[2]));
    }
    return sum.divideScalar(chosen.length);
  }

  const duration = Math.max(...lanes.map((l) => l.times[l.times.length - 1]));
  const start = target(0);
  const distance = 3.2 * extent + (followAll ? 1.2 * laneSpread : 0);
  controls.target.copy(start);
  camera.position.copy(start).add(new THREE.Vector3(0.55 * distance, -distance, 0.45 * distance));
  controls.update();

  // Controls and overlay.
  const $ = (id) => document.getElementById(id);
  const slider = $('time');
  slider.max = duration.toFixed(3);
  slider.step = (1 / doc.fps).toFixed(4);
  let t = Math.min(parseFloat(opts.get('t') || '0') || 0, duration);
  let playing = !opts.has('t');
  let speed = parseFloat(opts.get('speed') || '1');
  $('speed').value = String(speed);
  if ($('speed').value === '') { speed = 1; $('speed').value = '1'; }
  const esc = (s) => String(s).replace(/[&<>"']/g, (c) => `&#${c.charCodeAt(0)};`);
  const fmt = (v, d) => (v >= 0 ? '+' : '−') + Math.abs(v).toFixed(d);

  function overlay() {
    const rows = lanes.map((lane) => {
      const f = frameAt(lane, t);
      const p = torsoAt(lane, f);
      const o = lane.outcome;
      let status, x = 0, y = 0;
      if (t < lane.walk_start) {
        status = 'settling';
      } else {
        x = p[0] - lane.start[0];
        y = p[1] - lane.start[1];
        status = 'walking';
      }
      const end = lane.times[lane.times.length - 1];
      if (t >= end - 1e-6) {
        if (o.unstable) status = '<b class="bad">posture not held</b>';
        else if (o.fell) status = `<b class="bad">FELL at ${(lane.walk_start + o.time).toFixed(2)} s</b>`;
        else status = 'finished';
      } else if (o.fell) {
        status += ` <span class="bad">(falls at ${(lane.walk_start + o.time).toFixed(2)} s)</span>`;
      }
      return `<tr><td class="lab">${esc(lane.label)}</td><td>${fmt(x, 2)} m</td><td>${fmt(y, 2)} m</td>` +
        `<td>${status}</td></tr>`;
    });
    $('overlay').innerHTML = `<div class="title">${esc(doc.robot)} · t = ${t.toFixed(2)} s</div>` +
      '<table><tr><th>walk</th><th>distance</th><th>lateral</th><th></th></tr>' +
      rows.join('') + '</table>';
  }

  function probe() {
    // Where lane 0's torso is on screen, for tests and scripts: normalized device coordinates
    // (−1 … 1, y up; independent of the window's size) and CSS pixels.
    const lane = lanes[0];
    const p = torsoAt(lane, frameAt(lane, t));
    const v = new THREE.Vector3(p[0] + lane.offset[0], p[1] + lane.offset[1], p[2]).project(camera);
    const el = $('probe');
    el.dataset.ndcX = v.x.toFixed(4);
    el.dataset.ndcY = v.y.toFixed(4);
    el.dataset.x = ((v.x + 1) / 2 * window.innerWidth).toFixed(1);
    el.dataset.y = ((1 - v.y) / 2 * window.innerHeight).toFixed(1);
    el.dataset.t = t.toFixed(3);
    el.dataset.frames = lanes.map((l) => l.times.length).join(',');
  }

  function draw() {
    for (const lane of lanes) pose(lane, frameAt(lane, t));
    const goal = target(t);
    camera.position.add(goal.clone().sub(controls.target));
    controls.target.copy(goal);
    controls.update();
    renderer.render(world, camera);
    slider.value = t.toFixed(3);
    $('play').textContent = playing ? '❚❚' : '▶';
    overlay();
    probe();
  }

  function resize() {
    renderer.setSize(window.innerWidth, window.innerHeight);
    camera.aspect = window.innerWidth / Math.max(1, window.innerHeight);
    camera.updateProjectionMatrix();
    draw();
  }
  window.addEventListener('resize', resize);

  $('play').addEventListener('click', () => {
    if (!playing && t >= duration) t = 0;
    playing = !playing;
    draw();
  });
  slider.addEventListener('input', () => { t = parseFloat(slider.value); draw(); });
  $('speed').addEventListener('change', () => { speed = parseFloat($('speed').value); });
  window.addEventListener('keydown', (e) => {
    if (e.key === ' ') { $('play').click(); e.preventDefault(); }
  });

  let last = null;
  function tick(now) {
    if (playing && last !== null) {
      t = Math.min(duration, t + speed * (now - last) / 1000);
      if (t >= duration) playing = false;
    }
    last = now;
    draw();
    requestAnimationFrame(tick);
  }
  resize();
  requestAnimationFrame(tick);
})();
