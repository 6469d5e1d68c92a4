// The 3D view: one three.js group per MuJoCo body, holding that body's geoms at their poses in the body;
// frames move the groups. MuJoCo is z-up with quaternions (w, x, y, z); three.js takes (x, y, z, w).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

THREE.Object3D.DEFAULT_UP.set(0, 0, 1);

const quat = (q) => new THREE.Quaternion(q[1], q[2], q[3], q[0]);

function geometry(g) {
  const [a, b, c] = g.size;
  switch (g.type) {
    case 'plane': return new THREE.PlaneGeometry(2 * a, 2 * b);
    // A small sphere (a pad's contact point: a few pixels on screen) needs few facets; software renderers pay
    // for every triangle.
    case 'sphere': return a < 0.02 ? new THREE.SphereGeometry(a, 8, 6) : new THREE.SphereGeometry(a, 24, 16);
    case 'ellipsoid': return new THREE.SphereGeometry(1, 24, 16).scale(a, b, c);
    case 'box': return new THREE.BoxGeometry(2 * a, 2 * b, 2 * c);
    // three.js builds these along y; MuJoCo's run along z.
    case 'capsule': return new THREE.CapsuleGeometry(a, 2 * b, 8, 16).rotateX(Math.PI / 2);
    case 'cylinder': return new THREE.CylinderGeometry(a, a, 2 * b, 24).rotateX(Math.PI / 2);
    default: return null;
  }
}

export class Scene3D {
  constructor(container, scene) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: false });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xdde3ea);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(2, 1, 3);
    this.scene.add(sun);

    this.bodies = scene.bodies.map(() => new THREE.Group());
    this.bodies.forEach((g) => this.scene.add(g));
    for (const g of scene.geoms) {
      const geo = geometry(g);
      if (!geo) continue;
      const [r, gr, bl, alpha] = g.rgba;
      const material = new THREE.MeshLambertMaterial({
        color: new THREE.Color(r, gr, bl), transparent: alpha < 1, opacity: alpha,
        side: g.type === 'plane' ? THREE.DoubleSide : THREE.FrontSide });
      const mesh = new THREE.Mesh(geo, material);
      mesh.position.fromArray(g.pos);
      mesh.quaternion.copy(quat(g.quat));
      mesh.name = g.name;
      this.bodies[g.body].add(mesh);
    }
    this.grid = new THREE.GridHelper(3, 30, 0x888888, 0xbbbbbb);
    this.grid.rotateX(Math.PI / 2);
    this.grid.position.z = 0.001;
    this.scene.add(this.grid);

    this.camera = new THREE.PerspectiveCamera(45, 1.6, 0.01, 50);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.cameras = scene.cameras;
    this.grasps = [];
    this.showFrames = true;
    this.showForces = false;
    this.showMoments = false;
    this.showCones = false;
    // Per grasp, its pads' friction cones (half-angle atan(mu) about the closing axis, both ways), from the
    // scene's grasps (closing axis in the grasp frame, the controller's mu); none for a grasp without pads.
    this.coneSpecs = scene.grasps ?? [];
    // The orbit target follows the object (its body is named "object"), eased so the view does not shake.
    this.follow = true;
    this.objectBody = scene.bodies.indexOf('object');
    this.objectAt = null;
    if (this.cameras.length) this.usePreset((this.cameras.find((c) => c.name === 'three_quarter') ?? this.cameras[0]).name);
    else { this.camera.position.set(1.5, 0, 0.8); this.controls.target.set(0, 0, 0.4); this.controls.update(); }
    this.renders = 0;
    // Dynamic resolution: a machine that cannot draw the view at 45 frames a second (software rendering, a busy
    // CPU) gets fewer pixels, down to half, rather than a jerky view; back up after 5 s at the display's rate.
    this.pixelRatio = window.devicePixelRatio;
    this.rateWindow = { start: performance.now(), frames: 0, fast: 0 };
    this.resolutionChangedAt = performance.now();
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  // A MuJoCo camera looks along its -z with y up, as three.js cameras do: its pose is the camera's pose. The
  // orbit target is where it looks, as far away as the object (or the scene's middle). The cell's cameras are
  // framed for a view 1.6 times as wide as high: a narrower view steps back along the line of sight to keep
  // the cell's width in it.
  usePreset(name) {
    const c = this.cameras.find((x) => x.name === name);
    if (!c) return;
    const pos = new THREE.Vector3().fromArray(c.pos);
    const forward = new THREE.Vector3(0, 0, -1).applyQuaternion(quat(c.quat));
    const middle = this.objectAt ? this.objectAt.clone() : new THREE.Vector3(0, 0, 0.4);
    const distance = Math.max(0.3, middle.clone().sub(pos).dot(forward));
    const target = pos.clone().addScaledVector(forward, distance);
    const back = Math.max(1, 1.6 / (this.camera.aspect || 1.6));
    this.camera.fov = c.fovy;
    this.camera.position.copy(target).addScaledVector(forward, -distance * back);
    this.controls.target.copy(target);
    this.camera.updateProjectionMatrix();
    this.controls.update();
    this.preset = name;
  }

  resize() {
    const w = this.container.clientWidth, h = this.container.clientHeight;
    if (!w || !h) return;
    this.renderer.setSize(w, h, false);
    const first = !this.sized;
    this.sized = true;
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    if (first && this.preset) this.usePreset(this.preset);  // framed for the view's real shape
  }

  // poses: Float64Array, 7 per body (position, quaternion w x y z); grasps: 18 per grasp (point, row-major
  // rotation, force, moment), world.
  update(poses, grasps) {
    for (let b = 0; b < this.bodies.length && 7 * b + 6 < poses.length; ++b) {
      const p = poses.subarray(7 * b, 7 * b + 7);
      this.bodies[b].position.set(p[0], p[1], p[2]);
      this.bodies[b].quaternion.set(p[4], p[5], p[6], p[3]);
    }
    if (this.objectBody >= 0 && 7 * this.objectBody + 2 < poses.length) {
      const p = new THREE.Vector3().fromArray(poses, 7 * this.objectBody);
      if (!this.objectAt) this.objectAt = p.clone();
      this.objectAt.copy(p);
      if (this.follow && !this.push?.active) this.controls.target.lerp(p, 0.1);  // still while pushing
    }
    const n = grasps.length / 18;
    this.lastGrasps = grasps;  // what the arrows show (for the browser tests; this frame's own array)
    while (this.grasps.length < n) {
      const axes = new THREE.AxesHelper(0.08);
      const arrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, 0xd53f8c);
      const moment = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, 0x2b6cb0);
      this.scene.add(axes, arrow, moment);
      this.grasps.push({ axes, arrow, moment, cones: this.makeCones(this.coneSpecs[this.grasps.length]) });
    }
    for (let i = 0; i < n; ++i) {
      const g = grasps.subarray(18 * i, 18 * i + 18);
      const { axes, arrow } = this.grasps[i];
      axes.visible = this.showFrames;
      axes.position.set(g[0], g[1], g[2]);
      axes.quaternion.setFromRotationMatrix(new THREE.Matrix4().set(
        g[3], g[4], g[5], 0, g[6], g[7], g[8], 0, g[9], g[10], g[11], 0, 0, 0, 0, 1));
      const { cones } = this.grasps[i];
      if (cones) {
        cones.group.visible = this.showCones;
        cones.group.position.copy(axes.position);
        cones.group.quaternion.copy(axes.quaternion);  // the closing axis is fixed in the grasp frame
      }
      const f = new THREE.Vector3(g[12], g[13], g[14]);
      this.placeArrow(arrow, this.showForces, g, f, 0.01);  // 1 cm per newton
      // The moment on the object about the grasp point, as its axis (right-handed): 1 cm per 0.02 N m.
      this.placeArrow(this.grasps[i].moment, this.showMoments, g, new THREE.Vector3(g[15], g[16], g[17]), 0.5);
    }
  }

  // An arrow from the grasp point g along v, `scale` m per unit of v, up to 0.3 m; hidden when asked or too
  // short to see.
  placeArrow(arrow, show, g, v, scale) {
    const length = Math.min(0.3, v.length() * scale);
    arrow.visible = show && length > 1e-4;
    if (!arrow.visible) return;
    arrow.position.set(g[0], g[1], g[2]);
    arrow.setDirection(v.normalize());
    arrow.setLength(length, Math.min(0.04, 0.3 * length), Math.min(0.02, 0.15 * length));
  }

  // Two translucent cones with their apex at the grasp point, opening along +n and -n (n the closing axis, in
  // the grasp frame), half-angle atan(mu), 5 cm long: the directions a pad's contact force may take.
  makeCones(spec) {
    if (!spec || !spec.pads) return null;
    const group = new THREE.Group();
    const length = 0.05, radius = spec.mu * length;
    const material = new THREE.MeshLambertMaterial({ color: 0x2c7a7b, transparent: true, opacity: 0.35,
      depthWrite: false, side: THREE.DoubleSide });
    const n = new THREE.Vector3().fromArray(spec.closing_axis).normalize();
    for (const sign of [1, -1]) {
      const geo = new THREE.ConeGeometry(radius, length, 24, 1, true);
      geo.translate(0, -length / 2, 0);  // apex at the origin, opening along -y
      const cone = new THREE.Mesh(geo, material);
      cone.quaternion.setFromUnitVectors(new THREE.Vector3(0, -1, 0), n.clone().multiplyScalar(sign));
      group.add(cone);
    }
    group.visible = false;
    this.scene.add(group);
    return { group, mu: spec.mu };
  }

  // A change of resolution clears the canvas: it comes before the frame is drawn, never after.
  render() {
    this.adaptResolution();
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
    ++this.renders;
  }

  // A push by hand (PushDrag below): `send(force)` about every 100 ms while a Shift-drag on the object lasts,
  // and [0, 0, 0] when it ends. `push` says what it does (for the browser tests), `pushArrow` shows it.
  enablePush(send) {
    this.pushArrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, 0xdd6b20);
    this.pushArrow.visible = false;
    this.scene.add(this.pushArrow);
    this.push = { active: false, force: [0, 0, 0], sent: 0 };
    this.pushDrag = new PushDrag(this, send);
  }

  adaptResolution() {
    const w = this.rateWindow, now = performance.now();
    ++w.frames;
    if (now - w.start < 1000) return;
    const rate = (1000 * w.frames) / (now - w.start);
    const full = window.devicePixelRatio;
    let ratio = this.pixelRatio;
    w.fast = rate >= 55 ? w.fast + 1 : 0;
    if (rate < 45 && ratio > full / 2) ratio = Math.max(full / 2, ratio - full / 4);
    else if (w.fast >= 5 && ratio < full) { ratio = Math.min(full, ratio + full / 4); w.fast = 0; }
    if (ratio !== this.pixelRatio) {
      this.pixelRatio = ratio;
      this.resolutionChangedAt = now;
      this.renderer.setPixelRatio(ratio);
      this.resize();
    }
    w.start = now;
    w.frames = 0;
  }
}

// A Shift-drag on the object pushes it the way the pointer goes, kStiffness N per m of the pointer's way from
// where it grabbed (in the plane through that point facing the camera), at most kMax N: holding the pointer
// still holds the force, whatever the object does. The force acts at the object's COM; the run holds each push
// 0.3 s unless renewed, so it is sent every kEvery ms, and [0, 0, 0] ends it. Orbiting waits while it lasts.
class PushDrag {
  static kStiffness = 200;
  static kMax = 30;
  static kEvery = 100;

  constructor(view, send) {
    this.view = view;
    this.send = send;
    this.ray = new THREE.Raycaster();
    this.grab = null;  // the point grabbed (in the object's frame), where the drag began and is, its plane
    const canvas = view.renderer.domElement;
    canvas.addEventListener('pointerdown', (e) => this.down(e), { capture: true });
    canvas.addEventListener('pointermove', (e) => this.move(e));
    canvas.addEventListener('pointerup', () => this.end());
    canvas.addEventListener('pointercancel', () => this.end());
  }

  aim(e) {
    const r = this.view.renderer.domElement.getBoundingClientRect();
    const at = new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
    this.ray.setFromCamera(at, this.view.camera);
  }

  down(e) {
    const v = this.view;
    if (!e.shiftKey || v.objectBody < 0) return;
    this.aim(e);
    const hit = this.ray.intersectObject(v.bodies[v.objectBody], true)[0];
    if (!hit) return;
    e.preventDefault();
    e.stopImmediatePropagation();
    v.controls.enabled = false;
    const normal = v.camera.getWorldDirection(new THREE.Vector3());
    this.grab = { local: v.bodies[v.objectBody].worldToLocal(hit.point.clone()), start: hit.point.clone(),
                  at: hit.point.clone(), plane: new THREE.Plane().setFromNormalAndCoplanarPoint(normal, hit.point) };
    v.renderer.domElement.setPointerCapture(e.pointerId);
    v.push.active = true;
    this.sendNow();
    this.timer = setInterval(() => this.sendNow(), PushDrag.kEvery);
  }

  move(e) {
    if (!this.grab) return;
    this.aim(e);
    this.ray.ray.intersectPlane(this.grab.plane, this.grab.at);
  }

  sendNow() {
    const v = this.view, g = this.grab;
    const f = g.at.clone().sub(g.start).multiplyScalar(PushDrag.kStiffness);
    if (f.length() > PushDrag.kMax) f.setLength(PushDrag.kMax);
    const from = g.local.clone().applyMatrix4(v.bodies[v.objectBody].matrixWorld);
    v.placeArrow(v.pushArrow, true, [from.x, from.y, from.z], f.clone(), 0.01);
    v.push.force = [f.x, f.y, f.z];
    v.push.sent++;
    this.send(v.push.force);
  }

  end() {
    if (!this.grab) return;
    const v = this.view;
    this.grab = null;
    clearInterval(this.timer);
    v.controls.enabled = true;
    v.pushArrow.visible = false;
    v.push.active = false;
    v.push.force = [0, 0, 0];
    this.send([0, 0, 0]);
  }
}
