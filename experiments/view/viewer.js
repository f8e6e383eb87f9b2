// duet view: plays one run in 3-D (README, "Watch a run"; DESIGN §12).
//
// Reads the page's data (duet.view/1, written by experiments/view.cpp from a
// trajectory file), poses every arm by its own forward kinematics of the
// Panda's modified-DH table (the same table as core/panda.hpp, carried in the
// data), draws the collision geometry (capsules, hand, open fingers), moves
// carried objects with the hand that holds them, and offers a timeline on the
// makespan's time axis.  window.duetView exposes what it computes, so that a
// browser test can compare it with the C++ model (tests/browser).
//
// A failed pick (duet view --replan, data.failure): the steps are those
// executed before the replan's step, and the page holds still at their end,
// with the failing robot's arm at its nearest colliding IK solution, the
// piece of the arm named first in its contact in red and what it touches in
// magenta, and the replan's caption and its most frequent contacts in the panel.
(function () {
  'use strict';
  const data = JSON.parse(document.getElementById('duet-data').textContent);
  const P = data.panda;
  const M = data.scene.robots.length;
  const J = P.dh.length; // 7 joints per arm
  const failure = data.failure || null;

  // ---- rigid transforms {R: row-major 3x3, p: 3}, in double precision ----
  const ident = () => ({ R: [1, 0, 0, 0, 1, 0, 0, 0, 1], p: [0, 0, 0] });
  function compose(a, b) {
    const A = a.R, B = b.R, R = new Array(9), p = new Array(3);
    for (let i = 0; i < 3; ++i) {
      for (let j = 0; j < 3; ++j) R[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
      p[i] = a.p[i] + A[3 * i] * b.p[0] + A[3 * i + 1] * b.p[1] + A[3 * i + 2] * b.p[2];
    }
    return { R: R, p: p };
  }
  function inverse(a) {
    const R = [a.R[0], a.R[3], a.R[6], a.R[1], a.R[4], a.R[7], a.R[2], a.R[5], a.R[8]];
    const p = [0, 1, 2].map((i) => -(R[3 * i] * a.p[0] + R[3 * i + 1] * a.p[1] + R[3 * i + 2] * a.p[2]));
    return { R: R, p: p };
  }
  const col = (f, j) => [f.R[j], f.R[3 + j], f.R[6 + j]];
  function translation(x, y, z) { const f = ident(); f.p = [x, y, z]; return f; }
  function rotZ(yaw) {
    const c = Math.cos(yaw), s = Math.sin(yaw);
    return { R: [c, -s, 0, s, c, 0, 0, 0, 1], p: [0, 0, 0] };
  }

  // Frames of one arm in its base frame, as core/panda.hpp link_frames: [0]
  // link0, [1..7] DH frames (Craig: RotX(alpha) TransX(a) RotZ(q) TransZ(d)),
  // [8] flange, [9] hand (flange turned by hand_yaw about z), [10] tool centre point.
  function linkFrames(q) {
    const f = [ident()];
    for (let i = 0; i < J; ++i) {
      const row = P.dh[i], ca = Math.cos(row.alpha), sa = Math.sin(row.alpha);
      const c = Math.cos(q[i]), s = Math.sin(q[i]);
      f.push(compose(f[i], { R: [c, -s, 0, s * ca, c * ca, -sa, s * sa, c * sa, ca], p: [row.a, -sa * row.d, ca * row.d] }));
    }
    const f7 = f[J], z7 = col(f7, 2);
    f.push({ R: f7.R.slice(), p: [0, 1, 2].map((i) => f7.p[i] + z7[i] * P.flange_d) });
    const f8 = f[J + 1], ch = Math.cos(P.hand_yaw), sh = Math.sin(P.hand_yaw);
    const x8 = col(f8, 0), y8 = col(f8, 1), R9 = f8.R.slice();
    for (let i = 0; i < 3; ++i) {
      R9[3 * i] = x8[i] * ch + y8[i] * sh;
      R9[3 * i + 1] = y8[i] * ch - x8[i] * sh;
    }
    f.push({ R: R9, p: f8.p.slice() });
    const f9 = f[J + 2], z9 = col(f9, 2);
    f.push({ R: f9.R.slice(), p: [0, 1, 2].map((i) => f9.p[i] + z9[i] * P.tcp_z) });
    return f;
  }
  const bases = data.scene.robots.map((r) => compose(translation(r.base[0], r.base[1], r.base[2]), rotZ(r.base_yaw)));
  // Every frame of robot `robot` (1-based) in the world.
  function worldFrames(robot, q) { return linkFrames(q).map((f) => compose(bases[robot - 1], f)); }
  function tcpWorld(robot, q) { const f = worldFrames(robot, q); return f[f.length - 1]; }

  // ---- the timeline: steps back to back, each as long as its duration ----
  const steps = data.steps;
  let clock = 0;
  for (const s of steps) { s.start = clock; clock += s.duration_s; s.end = clock; }
  const total = clock;

  function stepAt(t) {
    let lo = 0, hi = steps.length - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (steps[mid].start <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }
  // The sample row at time tau of a step, linearly interpolated (held after the last sample: the gripper acts).
  function rowAt(step, tau) {
    const rows = step.samples;
    if (tau <= rows[0][0]) return rows[0];
    const last = rows[rows.length - 1];
    if (tau >= last[0]) return last;
    let lo = 0, hi = rows.length - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (rows[mid][0] <= tau) lo = mid; else hi = mid;
    }
    const a = rows[lo], b = rows[hi], span = b[0] - a[0], w = span > 0 ? (tau - a[0]) / span : 0;
    return a.map((v, i) => v + (b[i] - v) * w);
  }
  // Every robot's configuration at run time t.
  function configurations(t) {
    if (steps.length === 0) return data.scene.robots.map((r) => r.standby.slice());
    const k = stepAt(Math.max(0, Math.min(total, t)));
    const row = rowAt(steps[k], t - steps[k].start);
    const qs = [];
    for (let r = 0; r < M; ++r) qs.push(row.slice(1 + J * r, 1 + J * (r + 1)));
    return qs;
  }
  // What the page draws at t: on a failure page, the failing arm at its nearest colliding solution.
  function drawn(t) {
    const qs = configurations(t);
    if (failure) qs[failure.robot - 1] = failure.nearest.q.slice();
    return qs;
  }

  // ---- objects: in the shelf, carried (from the first step that starts with
  // it in a hand to the last), then where the hand released it ----
  const objects = data.objects;
  const shelfPose = (o) => translation(o.x, o.y, o.h / 2);
  const carriage = objects.map(() => null);
  steps.forEach((s, k) => {
    for (const key of Object.keys(s.carrying)) {
      const o = s.carrying[key];
      if (o === null) continue;
      const robot = Number(key);
      if (!carriage[o]) carriage[o] = { robot: robot, first: k, last: k }; else carriage[o].last = k;
    }
  });
  carriage.forEach((c, o) => {
    if (!c) return;
    const first = steps[c.first], last = steps[c.last];
    const qGrasp = first.samples[0].slice(1 + J * (c.robot - 1), 1 + J * c.robot);
    c.grasp = compose(inverse(tcpWorld(c.robot, qGrasp)), shelfPose(objects[o])); // the object in the hand's frame
    const lastRow = last.samples[last.samples.length - 1];
    const qRelease = lastRow.slice(1 + J * (c.robot - 1), 1 + J * c.robot);
    c.release = compose(tcpWorld(c.robot, qRelease), c.grasp);
    c.placed = last.actions.some((a) => a.robot === c.robot && a.action === 'place' && a.object === o);
  });
  function objectPose(o, t, qs) {
    const c = carriage[o];
    if (!c || t < steps[c.first].start) return shelfPose(objects[o]);
    if (t < steps[c.last].end) return compose(tcpWorld(c.robot, qs[c.robot - 1]), c.grasp);
    return c.release;
  }

  // ---- the 3-D scene (z up, metres) ----
  const params = new URLSearchParams(location.hash.replace(/^#/, ''));
  const flat = params.get('mode') === 'flat'; // flat colours, no light: for pixel tests
  const host = document.getElementById('view');
  if (params.has('noui') || flat) document.body.classList.add('noui');
  THREE.Object3D.DefaultUp.set(0, 0, 1);
  const renderer = new THREE.WebGLRenderer({ antialias: !flat, preserveDrawingBuffer: true });
  renderer.setPixelRatio(flat ? 1 : window.devicePixelRatio || 1);
  renderer.setSize(host.clientWidth, host.clientHeight);
  renderer.setClearColor(flat ? 0xffffff : 0xf4f5f7);
  host.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(38, host.clientWidth / host.clientHeight, 0.02, 30);
  // The start view: from the robots' side, slightly to the right and above,
  // far enough that the shelf, the arms and the tables fit.
  const bounds = new THREE.Box3();
  {
    const s = data.scene.shelf;
    bounds.expandByPoint(new THREE.Vector3(-s.width / 2 - s.wall, 0, 0)).expandByPoint(new THREE.Vector3(s.width / 2 + s.wall, s.depth + s.wall, s.height + s.wall));
    for (const r of data.scene.robots) bounds.expandByPoint(new THREE.Vector3(r.base[0], r.base[1], r.base[2]));
    for (const t of data.scene.tables) bounds.expandByPoint(new THREE.Vector3(...t.lo)).expandByPoint(new THREE.Vector3(...t.hi));
  }
  const centre = bounds.getCenter(new THREE.Vector3()), radius = bounds.getSize(new THREE.Vector3()).length() / 2;
  const halfFov = Math.min(camera.fov, (2 * Math.atan(Math.tan((camera.fov * Math.PI) / 360) * camera.aspect) * 180) / Math.PI) * Math.PI / 360;
  camera.position.copy(centre).addScaledVector(new THREE.Vector3(0.3, -1, 0.55).normalize(), (radius / Math.sin(halfFov)) * 0.8);
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  controls.enableDamping = false;
  controls.update();
  if (!flat) {
    scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8f99, 0.75));
    const sun = new THREE.DirectionalLight(0xffffff, 0.65);
    sun.position.set(1.5, -2.5, 3.0);
    scene.add(sun);
  }
  const palette = [0xd62728, 0x1f77b4, 0x2ca02c, 0x9467bd, 0xff7f0e, 0x8c564b];
  const robotColour = (robot) => palette[(robot - 1) % palette.length];
  const flatRobot = [0xff0000, 0x0000ff, 0x00ff00, 0xff00ff, 0x00ffff, 0xffff00];
  function material(colour, options) {
    const o = options || {};
    if (flat) return new THREE.MeshBasicMaterial({ color: o.flat !== undefined ? o.flat : 0x888888, transparent: !!o.opacity, opacity: o.opacity || 1, depthWrite: !o.opacity });
    return new THREE.MeshStandardMaterial({ color: colour, roughness: 0.65, metalness: 0.05, transparent: !!o.opacity,
      opacity: o.opacity || 1, depthWrite: !o.opacity, emissive: o.emissive || 0x000000 });
  }
  const toMatrix = (f, m) => m.set(f.R[0], f.R[1], f.R[2], f.p[0], f.R[3], f.R[4], f.R[5], f.p[1], f.R[6], f.R[7], f.R[8], f.p[2], 0, 0, 0, 1);
  function box(centre, size, mat) {
    const mesh = new THREE.Mesh(new THREE.BoxBufferGeometry(size[0], size[1], size[2]), mat);
    mesh.position.set(centre[0], centre[1], centre[2]);
    return mesh;
  }

  // The shelf: floor, ceiling, side and back walls around the interior (as planners/motion/collision_world.cpp).
  const shelfGroup = new THREE.Group();
  const slabNames = ['floor', 'ceiling', 'left wall', 'right wall', 'back wall']; // the failure atlas's words, in this order
  const slabs = [];
  {
    const s = data.scene.shelf, t = s.wall, half = s.width / 2;
    slabs.push(
      [[0, s.depth / 2 + t / 2, -t / 2], [s.width + 2 * t, s.depth + t, t]],
      [[0, s.depth / 2 + t / 2, s.height + t / 2], [s.width + 2 * t, s.depth + t, t]],
      [[-half - t / 2, s.depth / 2 + t / 2, s.height / 2], [t, s.depth + t, s.height]],
      [[half + t / 2, s.depth / 2 + t / 2, s.height / 2], [t, s.depth + t, s.height]],
      [[0, s.depth + t / 2, s.height / 2], [s.width, t, s.height]]);
    slabs.forEach(([c, size], i) => {
      const mesh = box(c, size, material(0xb8a27a, { opacity: i === 0 ? 0.55 : 0.16, flat: 0xdddddd }));
      mesh.renderOrder = 2;
      shelfGroup.add(mesh);
      if (!flat) {
        const edges = new THREE.LineSegments(new THREE.EdgesGeometry(mesh.geometry), new THREE.LineBasicMaterial({ color: 0x7a6a4f }));
        edges.position.copy(mesh.position);
        shelfGroup.add(edges);
      }
    });
  }
  scene.add(shelfGroup);
  // The tables under the place slots, and the slots.
  const tableMeshes = data.scene.tables.map((table) => {
    const c = [0, 1, 2].map((i) => (table.lo[i] + table.hi[i]) / 2), size = [0, 1, 2].map((i) => table.hi[i] - table.lo[i]);
    const mesh = box(c, size, material(0xd9cdb8, { flat: 0xcccccc }));
    scene.add(mesh);
    return mesh;
  });
  data.scene.robots.forEach((r) => {
    r.place_slots.forEach((slot) => {
      const ring = new THREE.Mesh(new THREE.RingBufferGeometry(0.028, 0.036, 32), new THREE.MeshBasicMaterial({ color: flat ? 0xaaaaaa : robotColour(r.id), transparent: !flat, opacity: 0.6 }));
      ring.position.set(slot[0], slot[1], slot[2] + 0.001);
      scene.add(ring);
    });
  });
  if (!flat) {
    const zMount = Math.min(...data.scene.robots.map((r) => r.base[2]));
    const grid = new THREE.GridHelper(3, 30, 0xc4c8cf, 0xdde0e5);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(0, -0.2, zMount);
    scene.add(grid);
  }

  // Objects: the target highlighted, relocated objects in their robot's colour with their order.
  const order = objects.map(() => null);
  {
    let n = 0;
    steps.forEach((s) => s.actions.forEach((a) => { if (a.action === 'pick') order[a.object] = { n: ++n, robot: a.robot }; }));
  }
  function label(text, colour) {
    const canvas = document.createElement('canvas');
    canvas.width = 128; canvas.height = 64;
    const g = canvas.getContext('2d');
    g.fillStyle = 'rgba(255,255,255,0.85)';
    g.fillRect(8, 6, 112, 52);
    g.strokeStyle = colour; g.lineWidth = 5; g.strokeRect(8, 6, 112, 52);
    g.fillStyle = colour; g.font = 'bold 38px sans-serif'; g.textAlign = 'center'; g.textBaseline = 'middle';
    g.fillText(text, 64, 33);
    const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: new THREE.CanvasTexture(canvas), depthTest: false }));
    sprite.scale.set(0.09, 0.045, 1);
    sprite.renderOrder = 10;
    return sprite;
  }
  const css = (hex) => '#' + hex.toString(16).padStart(6, '0');
  const labels = new THREE.Group();
  const objectMeshes = objects.map((o) => {
    const geometry = new THREE.CylinderBufferGeometry(o.r, o.r, o.h, 32);
    geometry.rotateX(Math.PI / 2); // three's cylinders stand along y; ours along z
    const target = o.id === data.target, rel = order[o.id];
    const colour = target ? 0xffc21a : rel ? new THREE.Color(robotColour(rel.robot)).lerp(new THREE.Color(0xffffff), 0.35).getHex() : 0xa7adb5;
    const mesh = new THREE.Mesh(geometry, material(colour, { flat: 0x999999, emissive: target ? 0x553c00 : 0 }));
    mesh.matrixAutoUpdate = false;
    scene.add(mesh);
    if (failure && o.id === failure.object) {
      const tag = label('#' + o.id + (target ? ' T' : ''), '#b00000'); // the object whose pick failed, by its id
      labels.add(tag);
      mesh.userData.tag = tag;
    } else if (rel || target) {
      const tag = label(target ? (rel ? rel.n + ' T' : 'T') : String(rel.n), rel ? css(robotColour(rel.robot)) : '#a07800');
      labels.add(tag);
      mesh.userData.tag = tag;
    }
    return mesh;
  });
  if (!flat) scene.add(labels);

  // Arms from their collision geometry: capsules (a segment swept by a radius) and the finger boxes,
  // each mesh under the failure atlas's name of its piece ("link 0".."link 7", "hand", "finger").
  const pieceName = (link) => (link <= J ? 'link ' + link : 'hand');
  const pieces = data.scene.robots.map(() => ({}));
  function addPiece(robot, name, mesh) { (pieces[robot - 1][name] = pieces[robot - 1][name] || []).push(mesh); }
  // `ghost`: translucent, for the failing arm where it was (failure pages).
  function buildArm(r, ghost) {
    const links = [];
    const group = new THREE.Group();
    for (let i = 0; i < J + 4; ++i) {
      const link = new THREE.Group();
      link.matrixAutoUpdate = false;
      group.add(link);
      links.push(link);
    }
    const failing = failure && failure.robot === r.id && !flat && !ghost; // grey, so that the red piece stands out
    const mat = material(failing ? 0xb9bec6 : robotColour(r.id), { flat: flatRobot[(r.id - 1) % flatRobot.length], opacity: ghost ? 0.25 : 0 });
    const dark = material(failing ? 0x6d737c : 0x3a3f47, { flat: flatRobot[(r.id - 1) % flatRobot.length], opacity: ghost ? 0.25 : 0 });
    const add = (name, mesh) => { if (!ghost) addPiece(r.id, name, mesh); return mesh; };
    for (const c of P.capsules) {
      const a = new THREE.Vector3(...c.a), b = new THREE.Vector3(...c.b), axis = b.clone().sub(a), length = axis.length();
      const piece = new THREE.Group();
      const body = add(pieceName(c.link), new THREE.Mesh(new THREE.CylinderBufferGeometry(c.radius, c.radius, length, 24, 1, true), c.link >= J + 2 ? dark : mat));
      body.position.copy(a.clone().add(b).multiplyScalar(0.5));
      if (length > 0) body.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), axis.clone().normalize());
      piece.add(body);
      for (const end of [a, b]) {
        const cap = add(pieceName(c.link), new THREE.Mesh(new THREE.SphereBufferGeometry(c.radius, 20, 14), c.link >= J + 2 ? dark : mat));
        cap.position.copy(end);
        piece.add(cap);
      }
      links[c.link].add(piece);
    }
    for (const f of P.fingers) links[f.link].add(add('finger', box(f.centre, f.size, dark)));
    scene.add(group);
    links.group = group;
    return links;
  }
  const arms = data.scene.robots.map((r) => buildArm(r, false));
  const ghost = failure ? buildArm(data.scene.robots[failure.robot - 1], true) : null; // the failing arm where it was
  if (ghost) ghost.group.visible = false;

  // Overlays: each robot's T-graph in the initial state and its plan O_R^i (paper §IV-A).
  const overlays = {};
  const zOverlay = 0.002;
  for (const g of data.tgraph) {
    const colour = robotColour(g.robot);
    const edges = new THREE.Group();
    const points = [];
    for (const [u, v] of g.edges) {
      const a = g.nodes[u], b = g.nodes[v];
      points.push(new THREE.Vector3(a.x, a.y, zOverlay), new THREE.Vector3(b.x, b.y, zOverlay));
    }
    const geometry = new THREE.BufferGeometry().setFromPoints(points);
    edges.add(new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ color: colour, transparent: true, opacity: 0.45 })));
    const node = g.nodes[0];
    const marker = new THREE.Mesh(new THREE.CircleBufferGeometry(0.012, 24), new THREE.MeshBasicMaterial({ color: colour }));
    marker.position.set(node.x, node.y, zOverlay);
    edges.add(marker);
    edges.visible = false;
    scene.add(edges);
    overlays['tgraph' + g.robot] = edges;
    // The plan as a ribbon of thin cylinders from the robot node through its objects.
    const plan = new THREE.Group();
    let from = node;
    for (const o of g.plan) {
      const to = objects[o], a = new THREE.Vector3(from.x, from.y, zOverlay * 2), b = new THREE.Vector3(to.x, to.y, zOverlay * 2);
      const axis = b.clone().sub(a), seg = new THREE.Mesh(new THREE.CylinderBufferGeometry(0.004, 0.004, axis.length(), 8),
        new THREE.MeshBasicMaterial({ color: colour }));
      seg.position.copy(a.clone().add(b).multiplyScalar(0.5));
      seg.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), axis.normalize());
      plan.add(seg);
      from = to;
    }
    plan.visible = false;
    scene.add(plan);
    overlays['plan' + g.robot] = plan;
  }

  // ---- a failed pick: the piece of the arm in red, what it touches in magenta ----
  const highlight = { piece: 0, touches: 0, kind: '' }; // meshes highlighted and what was touched, for the probe
  const notes = [];
  if (failure) {
    const red = material(0xe5122a, { flat: 0xff8000, emissive: 0x5a0000 });
    const magenta = material(0xe01bd0, { flat: 0x008080, emissive: 0x4a0044 });
    const paint = (meshes, mat) => { meshes.forEach((m) => { m.material = mat; }); return meshes.length; };
    const armMeshes = (robot) => [].concat(...Object.values(pieces[robot - 1] || {}));
    const R = failure.robot, own = pieces[R - 1], p = failure.piece, w = failure.touches;
    const frameOf = (name) => (name === 'hand' ? J + 2 : name === 'finger' ? J + 3 : Number(name.slice(5)));
    let at = null; // where the piece is: its frame's origin, for the nearest table
    const other = /^robot (\d+)$/.exec(p); // between two other arms: "robot 2 / robot 3"
    if (own[p]) {
      highlight.piece = paint(own[p], red);
      at = worldFrames(R, failure.nearest.q)[frameOf(p)].p;
    } else if (other && Number(other[1]) <= M) {
      highlight.piece = paint(armMeshes(Number(other[1])), red);
    }
    const slab = /^(front edge of the )?(.*)$/.exec(w), part = slabNames.indexOf(slab[2]);
    const thing = /^(object|robot) (\d+)$/.exec(w);
    if (part >= 0) {
      // The slab, translucent; or its front edge, the strip within the wall's thickness of the opening (y = 0), opaque.
      highlight.kind = 'shelf';
      const [c, size] = slabs[part], t = data.scene.shelf.wall, lo = c[1] - size[1] / 2, hi = Math.min(c[1] + size[1] / 2, t);
      const grow = (v) => v.map((x) => x + 0.003);
      if (slab[1] && hi > lo) scene.add(box([c[0], (lo + hi) / 2, c[2]], grow([size[0], hi - lo, size[2]]), magenta));
      else scene.add(box(c, grow(size), material(0xe01bd0, { flat: 0x008080, opacity: 0.45 })));
      highlight.touches = 1;
    } else if (w === 'table' && tableMeshes.length) {
      highlight.kind = 'table';
      let best = data.scene.tables.findIndex((x) => x.robot === R);
      if (at) {
        const gap = (x) => Math.hypot(...[0, 1, 2].map((i) => Math.max(x.lo[i] - at[i], 0, at[i] - x.hi[i])));
        data.scene.tables.forEach((x, i) => { if (best < 0 || gap(x) < gap(data.scene.tables[best])) best = i; });
      }
      highlight.touches = paint([tableMeshes[Math.max(best, 0)]], magenta);
    } else if (thing && thing[1] === 'object' && objectMeshes[Number(thing[2])]) {
      highlight.kind = 'object';
      highlight.touches = paint([objectMeshes[Number(thing[2])]], magenta);
    } else if (thing && thing[1] === 'robot' && Number(thing[2]) <= M) {
      highlight.kind = 'robot';
      highlight.touches = paint(armMeshes(Number(thing[2])), magenta);
      notes.push('The other arms are drawn where they were when the step began; in a step shared with another arm, the pick ' +
        'was checked against an arm that moves first at that arm\'s goal.');
    } else if (own[w]) {
      highlight.kind = 'self';
      highlight.touches = paint(own[w], magenta);
    }
    if (!highlight.piece || !highlight.touches) notes.push('Not drawn highlighted: ' + (!highlight.piece ? '"' + p + '"' : '') +
      (!highlight.piece && !highlight.touches ? ' and ' : '') + (!highlight.touches ? '"' + w + '"' : '') + '.');
  }

  // ---- posing everything at time t ----
  const scratch = new THREE.Matrix4();
  let now = 0;
  function poseArm(links, robot, q) {
    const f = worldFrames(robot, q);
    // link0..7 and the hand; the flange carries no geometry; the TCP neither.
    for (let i = 0; i < links.length; ++i) toMatrix(f[i], links[i].matrix);
    links.forEach((l) => l.matrixWorldNeedsUpdate = true);
  }
  function pose(t) {
    now = failure ? total : Math.max(0, Math.min(total, t)); // a failed pick holds still at its moment
    const qs = drawn(now);
    arms.forEach((links, r) => poseArm(links, r + 1, qs[r]));
    if (ghost) poseArm(ghost, failure.robot, configurations(now)[failure.robot - 1]);
    objectMeshes.forEach((mesh, o) => {
      toMatrix(objectPose(o, now, failure ? configurations(now) : qs), mesh.matrix);
      mesh.matrixWorldNeedsUpdate = true;
      const tag = mesh.userData.tag;
      if (tag) { scratch.copy(mesh.matrix); tag.position.setFromMatrixPosition(scratch); tag.position.z += objects[o].h / 2 + 0.03; }
    });
    renderer.render(scene, camera);
    ui.update(now);
  }

  // ---- the controls: play, pause, scrubber, speed, step list, overlays ----
  const ui = (function () {
    const $ = (id) => document.getElementById(id);
    const play = $('play'), scrub = $('scrub'), speed = $('speed'), clockText = $('clock'), current = $('current'), list = $('steps');
    const name = (a) => 'R' + a.robot + ' ' + a.action + (a.action === 'standby' ? (a.carrying ? ' (carrying ' + a.object + ')' : '') : ' ' + a.object) +
      (a.action === 'place' ? ' \u2192 slot ' + a.slot : '');
    $('title').textContent = data.run.method.toUpperCase() + ' on ' + data.run.instance + (failure ? ': a failed pick' : '');
    $('summary').textContent = objects.length + ' objects, target ' + data.target + ', ' + steps.length + ' steps, ' +
      order.filter((x) => x).length + ' relocated, makespan ' + total.toFixed(2) + ' s' + (data.run.success ? '' : ' (unsuccessful run)');
    if (failure) {
      document.body.classList.add('failure');
      $('failure').hidden = false;
      $('caption').textContent = failure.caption;
      $('summary').textContent = 'Replan ' + failure.replan + ' of the run (cause "' + failure.cause + '"): the scene after its first ' +
        steps.length + ' steps, ' + order.filter((x) => x).length + ' objects relocated, robot ' + failure.robot +
        '\'s arm (grey) at the colliding IK solution nearest its configuration then.';
      $('legend').textContent = 'Red: ' + (failure.piece || '?') + ' of robot ' + failure.robot + '. Magenta: ' + (failure.touches || '?') +
        '. #' + failure.object + ': the object it was to pick. ' + notes.join(' ');
      const table = $('contacts');
      const row = (cells, tag) => {
        const tr = document.createElement('tr');
        cells.forEach((text) => { const td = document.createElement(tag || 'td'); td.textContent = text; tr.appendChild(td); });
        table.appendChild(tr);
      };
      row(['first contact', 'IK solutions'], 'th');
      let listed = 0;
      for (const [what, n] of failure.contacts) { row([what, String(n)]); listed += n; }
      if (failure.contact_kinds > failure.contacts.length)
        row([(failure.contact_kinds - failure.contacts.length) + ' more kinds', String(failure.colliding - listed)]);
    }
    scrub.max = String(total);
    const rows = steps.map((s, k) => {
      const li = document.createElement('li');
      li.innerHTML = '<b>' + (k + 1) + '</b> <span class="t">' + s.start.toFixed(2) + ' s</span> ';
      s.actions.forEach((a) => {
        const span = document.createElement('span');
        span.className = 'act';
        span.style.borderColor = css(robotColour(a.robot));
        // Coordinated shared steps: an arm that waits for the other says so, and every arm its own motion time.
        const own = (s.arms || []).find((x) => x.robot === a.robot);
        span.textContent = name(a) + (own && own.delay_s > 0 ? ' (starts at +' + own.delay_s.toFixed(2) + ' s)' : '');
        if (own) span.title = 'moves ' + own.delay_s.toFixed(2) + '\u2013' + (own.delay_s + own.duration_s).toFixed(2) + ' s into the step';
        li.appendChild(span);
      });
      li.addEventListener('click', () => { setPlaying(false); pose(s.start + 1e-9); });
      list.appendChild(li);
      return li;
    });
    let shown = -1;
    const checks = document.querySelectorAll('[data-overlay]');
    checks.forEach((box) => {
      const key = box.getAttribute('data-overlay');
      const apply = () => {
        if (key === 'shelf') shelfGroup.visible = box.checked && !flat; // flat: nothing translucent over the arms
        else if (key === 'labels') labels.visible = box.checked;
        else if (key === 'then') { if (ghost) ghost.group.visible = box.checked; }
        else for (const k of Object.keys(overlays)) if (k.startsWith(key)) overlays[k].visible = box.checked;
        renderer.render(scene, camera);
      };
      box.addEventListener('change', apply);
      if (params.has('show')) box.checked = params.get('show').split(',').includes(key); // #show=tgraph,plan,labels,shelf
      apply();
    });
    play.addEventListener('click', () => setPlaying(!playing));
    scrub.addEventListener('input', () => { setPlaying(false); pose(Number(scrub.value)); });
    return {
      update(t) {
        scrub.value = String(t);
        clockText.textContent = t.toFixed(2) + ' / ' + total.toFixed(2) + ' s';
        const k = steps.length ? stepAt(t) : -1;
        if (k !== shown) {
          if (shown >= 0) rows[shown].classList.remove('now');
          if (k >= 0) { rows[k].classList.add('now'); if (playing) rows[k].scrollIntoView({ block: 'nearest' }); }
          shown = k;
          current.textContent = k >= 0 ? 'step ' + (k + 1) + ' of ' + steps.length + ': ' + steps[k].actions.map(name).join(', ') : '';
        }
        play.textContent = playing ? 'pause' : 'play';
      },
      speed() { return Number(speed.value); },
    };
  })();

  let playing = false, last = 0;
  function setPlaying(on) {
    playing = on && !failure; // a failed pick holds still
    if (playing && now >= total) now = 0;
    last = performance.now();
    ui.update(now);
  }
  function frame(ms) {
    if (playing) {
      const t = now + ((ms - last) / 1000) * ui.speed();
      if (t >= total) playing = false;
      pose(t);
    }
    last = ms;
    requestAnimationFrame(frame);
  }
  controls.addEventListener('change', () => renderer.render(scene, camera));
  window.addEventListener('resize', () => {
    camera.aspect = host.clientWidth / host.clientHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(host.clientWidth, host.clientHeight);
    renderer.render(scene, camera);
  });
  document.addEventListener('keydown', (e) => { if (e.key === ' ' && e.target === document.body) { e.preventDefault(); setPlaying(!playing); } });

  // #t=SECONDS poses the run there (paused); #play starts playing; #show=... picks the overlays.
  pose(params.has('t') ? Number(params.get('t')) : 0);
  if (params.has('play')) setPlaying(true);
  requestAnimationFrame(frame);

  // What the page computes, for tests and for the console.
  window.duetView = {
    revision: THREE.REVISION,
    makespan: total,
    setTime: (t) => { setPlaying(false); pose(t); },
    failure: failure,
    highlight: highlight,
    time: () => now,
    configurations: configurations,
    worldFrames: worldFrames,
    objectPose: (o, t) => objectPose(o, t, configurations(t)),
    // The poses at `count` times spread over the run: every robot's q and
    // world frames, and every object's pose at the end.
    probe(count, at) {
      const times = at ? at.slice() : [];
      for (let i = 0; i < count; ++i) times.push(count > 1 ? (total * i) / (count - 1) : 0);
      const arms = [], poses = [];
      for (const t of times) {
        const qs = configurations(t);
        qs.forEach((q, r) => arms.push({ t: t, robot: r + 1, q: q, frames: worldFrames(r + 1, q) }));
        poses.push({ t: t, objects: objects.map((o) => objectPose(o.id, t, qs)) });
      }
      const end = objects.map((o) => ({ id: o.id, pose: objectPose(o.id, total, configurations(total)), placed: !!(carriage[o.id] && carriage[o.id].placed) }));
      const out = { makespan: total, steps: steps.length, times: times, arms: arms, poses: poses, objects: end };
      if (failure) {
        // The failing arm as drawn, and what was highlighted.
        const q = drawn(total)[failure.robot - 1];
        out.failure = { robot: failure.robot, q: q, frames: worldFrames(failure.robot, q), highlight: highlight,
          caption: document.getElementById('caption').textContent, rows: document.querySelectorAll('#contacts tr').length };
      }
      return out;
    },
    ready: true,
  };
})();
