// The 3-D scene of a spatial motion (three.js): links as cylinders between
// their attachment points, joints and loads as balls, link shapes placed by
// their frames, obstacles, the end-effector trace, start and goal poses.
// Drag to orbit, wheel to zoom; the player moves it through time.
(function () {
  'use strict';
  const data = JSON.parse(document.getElementById('data').textContent);
  const frames = data.frames;
  const root = document.documentElement;
  const container = document.getElementById('scene3d');

  const v3 = (a, i) => new THREE.Vector3(a[3 * i], a[3 * i + 1], a[3 * i + 2]);

  // The scene's extent: every point of every sample, start, goal and the shapes.
  const bounds = new THREE.Box3();
  const count = frames.points[0].length / 3;
  for (const pose of frames.points.concat([data.start, data.goal])) {
    for (let i = 0; i < count; ++i) bounds.expandByPoint(v3(pose, i));
  }
  for (const s of data.shapes) {
    if (s.owner < 0) bounds.expandByPoint(new THREE.Vector3().fromArray(s.center));
  }
  const centre = bounds.getCenter(new THREE.Vector3());
  const radius = Math.max(bounds.getSize(new THREE.Vector3()).length() / 2, 1e-3);
  const stick = 0.012 * radius;

  THREE.Object3D.DefaultUp.set(0, 0, 1);  // the model's z is up
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  } catch (error) {
    container.textContent = 'This browser offers no WebGL: the 3-D scene cannot be shown.';
    root.dataset.webgl = '0';
    kinoatlasPlayer(data, () => {});
    return;
  }
  root.dataset.webgl = '1';
  const width = container.clientWidth;
  const height = container.clientHeight;
  renderer.setSize(width, height);
  renderer.setClearColor(0xffffff);
  container.appendChild(renderer.domElement);

  const scene = new THREE.Scene();
  scene.add(new THREE.AmbientLight(0xffffff, 0.55));
  const sun = new THREE.DirectionalLight(0xffffff, 0.65);
  sun.position.set(1, -1.5, 2.5);
  scene.add(sun);
  const grid = new THREE.GridHelper(4 * radius, 20, 0xcccccc, 0xe6e6e6);
  grid.rotation.x = Math.PI / 2;  // into the x-y plane
  grid.position.set(centre.x, centre.y, bounds.min.z);
  scene.add(grid);

  // The same oblique view as the strip's, from a distance that shows it all.
  const camera = new THREE.PerspectiveCamera(40, width / height, radius / 100, radius * 100);
  camera.position.copy(centre).add(new THREE.Vector3(1.0, -1.6, 0.9).normalize().multiplyScalar(3.2 * radius));
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  controls.update();

  const material = (colour, opacity) => new THREE.MeshStandardMaterial({
    color: colour, roughness: 0.6, metalness: 0.1, transparent: opacity < 1, opacity: opacity });

  // A shape's mesh in its owner's frame; cylinders and capsules along z.
  function shapeMesh(s, mat) {
    let object;
    if (s.kind === 'box') {
      object = new THREE.Mesh(new THREE.BoxBufferGeometry(s.size[0], s.size[1], s.size[2]), mat);
    } else if (s.kind === 'sphere') {
      object = new THREE.Mesh(new THREE.SphereBufferGeometry(s.radius, 24, 16), mat);
    } else {
      const body = new THREE.CylinderBufferGeometry(s.radius, s.radius, s.length, 32);
      body.rotateX(Math.PI / 2);
      object = new THREE.Group();
      object.add(new THREE.Mesh(body, mat));
      if (s.kind === 'capsule') {
        for (const end of [-0.5, 0.5]) {
          const ball = new THREE.Mesh(new THREE.SphereBufferGeometry(s.radius, 24, 16), mat);
          ball.position.z = end * s.length;
          object.add(ball);
        }
      }
    }
    object.position.fromArray(s.center);
    object.quaternion.fromArray(s.rotation);
    return object;
  }

  const linkGroups = new Map();  // link -> the group its shapes are in
  for (const link of data.sketch.shaped) {
    const group = new THREE.Group();
    scene.add(group);
    linkGroups.set(link, group);
  }
  for (const s of data.shapes) {  // the colours are the strip's (C++ chooses them)
    const mesh = shapeMesh(s, material(s.colour, s.owner < 0 ? 0.45 : 0.8));
    if (s.owner < 0) scene.add(mesh); else linkGroups.get(s.owner).add(mesh);
  }

  // The segments of each link's outline (a closed polygon past two points).
  const segments = [];
  data.sketch.links.forEach((points, link) => {
    if (points.length < 2) return;
    const closed = points.length > 2 ? points.concat([points[0]]) : points;
    for (let i = 0; i + 1 < closed.length; ++i) segments.push([closed[i], closed[i + 1], link === 0]);
  });

  const unitCylinder = new THREE.CylinderBufferGeometry(1, 1, 1, 12);  // along y
  const linkMaterial = material(0x1f3b73, 1);
  const baseMaterial = material(0x555555, 1);
  const sticks = segments.map(([a, b, base]) => {
    const mesh = new THREE.Mesh(unitCylinder, base ? baseMaterial : linkMaterial);
    scene.add(mesh);
    return { a, b, mesh };
  });
  const ball = new THREE.SphereBufferGeometry(1, 16, 12);
  const marks = [];
  const addMarks = (points, size, mat) => {
    for (const point of points) {
      const mesh = new THREE.Mesh(ball, mat);
      mesh.scale.setScalar(size);
      scene.add(mesh);
      marks.push({ point, mesh });
    }
  };
  addMarks(data.sketch.joints, 1.8 * stick, material(0xdddddd, 1));
  addMarks(data.sketch.loads, 3.0 * stick, material(0x444444, 1));

  // Thin lines: start (green) and goal (orange) poses, the end-effector trace.
  function poseLines(pose, colour) {
    const positions = [];
    for (const [a, b] of segments) positions.push(...v3(pose, a).toArray(), ...v3(pose, b).toArray());
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
    scene.add(new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ color: colour })));
  }
  poseLines(data.start, 0x2ca02c);
  poseLines(data.goal, 0xff7f0e);
  const ee = data.sketch.end_effector;
  if (ee >= 0) {
    const trace = frames.points.map((pose) => v3(pose, ee));
    scene.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(trace),
                             new THREE.LineBasicMaterial({ color: 0x1f77b4 })));
    const arrow = new THREE.Vector3().fromArray(data.goal_arrow);
    if (arrow.length() > 1e-6) {
      scene.add(new THREE.ArrowHelper(arrow.clone().normalize(), v3(data.goal, ee), arrow.length(), 0xff7f0e,
                                      4 * stick, 2.5 * stick));
    }
  }
  // The end effector link's frame (x red, y green, z blue): moving with the
  // motion, and in thin lines where the goal wants it.
  // Drawn over the link's own shapes (a platform's plate would hide it).
  const axesLength = 0.3 * radius;
  function frameAxes(thin) {
    const group = new THREE.Group();
    [0xd62728, 0x2ca02c, 0x1f77b4].forEach((colour, i) => {
      const axis = new THREE.Vector3().setComponent(i, 1);
      const arrow = thin ? new THREE.Line(new THREE.BufferGeometry().setFromPoints(
        [new THREE.Vector3(), axis.multiplyScalar(axesLength)]), new THREE.LineBasicMaterial({ color: colour }))
        : new THREE.ArrowHelper(axis, new THREE.Vector3(), axesLength, colour, 4 * stick, 2.5 * stick);
      arrow.traverse((part) => {
        if (part.material) Object.assign(part.material, { depthTest: false, transparent: true });
        part.renderOrder = 1;  // after the link's (transparent) shapes
      });
      group.add(arrow);
    });
    scene.add(group);
    return group;
  }
  const eeFrame = ee >= 0 && frames.end_effector.length > 0 ? frameAxes(false) : null;
  if (eeFrame) {
    const goalFrame = frameAxes(true);
    goalFrame.position.copy(v3(data.goal, ee));
    goalFrame.quaternion.fromArray(data.goal_orientation);
  }

  const up = new THREE.Vector3(0, 1, 0);
  let shown = -1;  // the frame on the canvas: software WebGL is slow, draw each once
  function drawScene(k) {
    if (k === shown) return;
    shown = k;
    const pose = frames.points[k];
    for (const s of sticks) {
      const a = v3(pose, s.a);
      const d = v3(pose, s.b).sub(a);
      const length = d.length();
      s.mesh.visible = length > 1e-9;
      if (!s.mesh.visible) continue;
      s.mesh.position.copy(a).addScaledVector(d, 0.5);
      s.mesh.quaternion.setFromUnitVectors(up, d.divideScalar(length));
      s.mesh.scale.set(stick, length, stick);
    }
    for (const m of marks) m.mesh.position.copy(v3(pose, m.point));
    if (eeFrame) {
      eeFrame.position.copy(v3(pose, ee));
      eeFrame.quaternion.fromArray(frames.end_effector[k]);
    }
    const f = frames.links[k];
    data.sketch.shaped.forEach((link, i) => {
      const group = linkGroups.get(link);
      group.position.fromArray(f, 7 * i);
      group.quaternion.fromArray(f, 7 * i + 3);
    });
    renderer.render(scene, camera);
  }

  controls.addEventListener('change', () => renderer.render(scene, camera));
  kinoatlasPlayer(data, drawScene);
  // How much of the canvas the first frame covers (the browser test reads it).
  const probe = document.createElement('canvas');
  probe.width = 120;
  probe.height = 100;
  const context = probe.getContext('2d');
  context.drawImage(renderer.domElement, 0, 0, probe.width, probe.height);
  const pixels = context.getImageData(0, 0, probe.width, probe.height).data;
  let drawn = 0;
  for (let i = 0; i < pixels.length; i += 4) {
    if (pixels[i] < 200 || pixels[i + 1] < 200 || pixels[i + 2] < 200) ++drawn;  // not the grid
  }
  root.dataset.sceneDrawn = (drawn / (probe.width * probe.height)).toFixed(3);
})();
