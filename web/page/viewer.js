// povscan viewer: one script for three pages.
//  - the live view (`povscan scan ... --live`): state pushed over Server-Sent Events, points and
//    images pulled at the page's own pace, so a slow page never holds the scan back;
//  - `povscan view DIR`: a finished scan served the same way, with a frame slider;
//  - the self-contained report.html: the same cloud and image panels fed from inlined data.
// It needs three.js r111 (THREE) and its OrbitControls, loaded before it.
(function () {
  'use strict';

  const povscan = (window.povscan = {});
  // Figures the tests read: points received, stripe samples drawn per camera, frames drawn.
  const stats = (povscan.stats = {
    pointsReceived: 0, stripe: [], framesDrawn: 0, status: 'starting', done: false,
    highlighted: 0, errors: [],
  });
  window.addEventListener('error', (e) => stats.errors.push(String(e.message)));

  // ---------------------------------------------------------------- colours
  const VIRIDIS = [[68, 1, 84], [71, 44, 122], [59, 81, 139], [44, 113, 142], [33, 144, 141],
    [39, 173, 129], [92, 200, 99], [170, 220, 50], [253, 231, 37]];
  function viridis(t) {
    const s = Math.min(1, Math.max(0, isFinite(t) ? t : 0)) * (VIRIDIS.length - 1);
    const k = Math.min(VIRIDIS.length - 2, Math.floor(s));
    const u = s - k, a = VIRIDIS[k], b = VIRIDIS[k + 1];
    return [(a[0] + u * (b[0] - a[0])) / 255, (a[1] + u * (b[1] - a[1])) / 255,
      (a[2] + u * (b[2] - a[2])) / 255];
  }
  // Signed error: blue (in front of the surface) - white - red (behind it).
  function diverging(t) {
    const s = Math.max(-1, Math.min(1, t));
    return s < 0 ? [1 + s, 1 + s, 1] : [1, 1 - s, 1 - s];
  }
  const CAMERA_COLOURS = [[0.12, 0.47, 0.71], [1.0, 0.5, 0.05], [0.17, 0.63, 0.17],
    [0.84, 0.15, 0.16]];
  const css = (c) => `rgb(${Math.round(c[0] * 255)},${Math.round(c[1] * 255)},${Math.round(c[2] * 255)})`;
  const FLAG_NAMES = ['valid', 'out of range', 'camera occluded', 'laser shadowed', 'grazing'];

  function fmt(v, digits) {
    if (v === null || v === undefined || !isFinite(v)) return '-';
    return Number(v).toFixed(digits === undefined ? 2 : digits);
  }
  function el(tag, attrs, parent) {
    const e = document.createElement(tag);
    for (const k in attrs || {}) {
      if (k === 'text') e.textContent = attrs[k]; else e.setAttribute(k, attrs[k]);
    }
    if (parent) parent.appendChild(e);
    return e;
  }

  // ---------------------------------------------------------------- the 3D view
  // The cloud grows in place: typed arrays doubled when full, only the new points uploaded.
  class CloudView {
    constructor(container, info) {
      this.container = container;
      this.info = info || {};
      this.renderer = new THREE.WebGLRenderer({antialias: false});
      this.renderer.setPixelRatio(1);
      this.renderer.setClearColor(0x1b1f24);
      container.appendChild(this.renderer.domElement);
      this.scene = new THREE.Scene();
      this.camera = new THREE.PerspectiveCamera(40, 1, 1, 1e5);
      this.camera.up.set(0, 0, 1);
      this.camera.position.set(0, -400, 300);
      this.controls = new THREE.OrbitControls(this.camera, this.renderer.domElement);
      this.controls.enableDamping = false;
      this.scene.add(new THREE.AxesHelper(20));
      this.n = 0;
      this.capacity = 0;
      this.mode = 'height';
      this.zMin = Infinity; this.zMax = -Infinity;
      this.errScale = 1e-4;
      this.highlightFrame = -1;
      this.fitted = false;
      this.geometry = new THREE.BufferGeometry();
      this.material = new THREE.PointsMaterial({size: 2, vertexColors: THREE.VertexColors,
        sizeAttenuation: false});
      this.points = new THREE.Points(this.geometry, this.material);
      this.points.frustumCulled = false;
      this.scene.add(this.points);
      this.hlGeometry = new THREE.BufferGeometry();
      this.highlight = new THREE.Points(this.hlGeometry,
          new THREE.PointsMaterial({size: 4, color: 0xff33cc, sizeAttenuation: false}));
      this.highlight.frustumCulled = false;
      this.scene.add(this.highlight);
      this.path = null;
      this.probe = this.makeProbe();
      this.scene.add(this.probe);
      this.grow(1 << 16);
      this.frameCount = 0;
      this.recolourPending = false;
      this.lastRecolour = 0;
      window.addEventListener('resize', () => this.resize());
      this.resize();
      // Drawn only when something changed: at once when the user turns the view, at most five
      // times a second for new data (points, the pose), so that a page left open beside a running
      // scan takes little CPU from it (headless or GPU-less browsers draw in software).
      this.dirty = true;
      this.moved = false;
      this.lastDraw = 0;
      this.controls.addEventListener('change', () => { this.moved = true; });
      const loop = () => {
        this.controls.update();
        const now = performance.now();
        if (this.moved || (this.dirty && now - this.lastDraw >= 200)) {
          this.dirty = this.moved = false;
          this.lastDraw = now;
          this.renderer.render(this.scene, this.camera);
          this.frameCount++;
          stats.framesDrawn++;
        }
        requestAnimationFrame(loop);
      };
      requestAnimationFrame(loop);
    }

    resize() {
      const w = Math.max(100, this.container.clientWidth);
      const h = Math.max(100, this.container.clientHeight);
      this.renderer.setSize(w, h, false);
      this.camera.aspect = w / h;
      this.camera.updateProjectionMatrix();
      this.dirty = true;
    }

    // The probe: its frame's axes, the laser fan and the measuring trapezoid (near to far range).
    makeProbe() {
      const g = new THREE.Group();
      g.matrixAutoUpdate = false;
      g.visible = false;
      g.add(new THREE.AxesHelper(25));
      const lz = this.info.laser || {};
      const near = lz.near_mm || 71, far = lz.far_mm || 242;
      const wn = (lz.width_near_mm || 31) / 2, wf = (lz.width_far_mm || 83) / 2;
      const fan = Math.tan(((lz.fan_half_angle_deg || 15) * Math.PI) / 180) * far;
      // The fan's edges, faint; the trapezoid the cameras measure in, bright.
      const fanLines = new THREE.BufferGeometry();
      fanLines.setAttribute('position', new THREE.Float32BufferAttribute([
        0, 0, 0, -fan, 0, far, 0, 0, 0, fan, 0, far], 3));
      g.add(new THREE.LineSegments(fanLines, new THREE.LineBasicMaterial({color: 0xff5050,
        transparent: true, opacity: 0.35})));
      const trapezoid = new THREE.BufferGeometry();
      trapezoid.setAttribute('position', new THREE.Float32BufferAttribute([
        -wn, 0, near, wn, 0, near, wn, 0, near, wf, 0, far, wf, 0, far, -wf, 0, far,
        -wf, 0, far, -wn, 0, near], 3));
      g.add(new THREE.LineSegments(trapezoid, new THREE.LineBasicMaterial({color: 0xffd54f,
        transparent: true, opacity: 0.7})));
      return g;
    }

    setPose(p, R) {
      if (!p || !R) return;
      const m = new THREE.Matrix4();
      m.set(R[0], R[1], R[2], p[0], R[3], R[4], R[5], p[1], R[6], R[7], R[8], p[2], 0, 0, 0, 1);
      this.probe.matrix.copy(m);
      this.probe.matrixWorldNeedsUpdate = true;
      this.probe.visible = true;
      this.dirty = true;
    }

    // frames: [[x, y, z, pass], ...] laser origins of every planned frame.
    setPath(frames) {
      if (this.path) { this.scene.remove(this.path); this.path.geometry.dispose(); }
      this.pathFrames = frames;
      const pos = new Float32Array(frames.length * 3), col = new Float32Array(frames.length * 3);
      frames.forEach((f, i) => { pos.set([f[0], f[1], f[2]], 3 * i); col.set([0.55, 0.55, 0.6], 3 * i); });
      const geo = new THREE.BufferGeometry();
      geo.setAttribute('position', new THREE.BufferAttribute(pos, 3));
      geo.setAttribute('color', new THREE.BufferAttribute(col, 3));
      this.path = new THREE.Line(geo, new THREE.LineBasicMaterial({vertexColors: THREE.VertexColors}));
      this.path.frustumCulled = false;
      this.scene.add(this.path);
      this.pathDone = -1;
      this.dirty = true;
      // Framed once on the path when it first arrives (the live view and `view`).
      if (frames.length && (!this.fitted || (this.info.fitPath && !this.pathFitted))) {
        this.pathFitted = true;
        this.fit();
      }
    }

    // Frames up to `frame` are done: drawn orange, the rest grey.
    setPathProgress(frame) {
      if (!this.path || frame === this.pathDone) return;
      const col = this.path.geometry.attributes.color;
      for (let i = 0; i < this.pathFrames.length; i++) {
        const c = i <= frame ? [1.0, 0.6, 0.1] : [0.55, 0.55, 0.6];
        col.array.set(c, 3 * i);
      }
      col.needsUpdate = true;
      this.pathDone = frame;
      this.dirty = true;
    }

    grow(need) {
      if (need <= this.capacity) return;
      let cap = Math.max(this.capacity, 1 << 16);
      while (cap < need) cap *= 2;
      const copy = (Old, n) => { const a = new Old.constructor(cap * n); a.set(Old.subarray(0, this.n * n)); return a; };
      if (this.capacity) {
        this.pos = copy(this.pos, 3); this.col = copy(this.col, 3);
        this.err = copy(this.err, 1); this.frame = copy(this.frame, 1); this.cam = copy(this.cam, 1);
      } else {
        this.pos = new Float32Array(cap * 3); this.col = new Float32Array(cap * 3);
        this.err = new Float32Array(cap); this.frame = new Uint32Array(cap); this.cam = new Uint8Array(cap);
      }
      this.capacity = cap;
      this.geometry.dispose();
      this.geometry.setAttribute('position', new THREE.BufferAttribute(this.pos, 3));
      this.geometry.setAttribute('color', new THREE.BufferAttribute(this.col, 3));
      this.geometry.setDrawRange(0, this.n);
    }

    reset() {
      this.n = 0;
      this.zMin = Infinity; this.zMax = -Infinity;
      this.geometry.setDrawRange(0, 0);
      this.dirty = true;
      stats.pointsReceived = 0;
      this.setHighlight(-1);
    }

    // Appends packed records (web/page_data.h PointRecord: f32 x y z error, u32 frame camera).
    append(buffer) {
      const f = new Float32Array(buffer), u = new Uint32Array(buffer);
      const count = Math.floor(f.length / 6);
      if (!count) return 0;
      this.grow(this.n + count);
      const start = this.n;
      let rangeChanged = false;
      for (let i = 0; i < count; i++) {
        const j = start + i, z = f[6 * i + 2];
        this.pos[3 * j] = f[6 * i]; this.pos[3 * j + 1] = f[6 * i + 1]; this.pos[3 * j + 2] = z;
        this.err[j] = f[6 * i + 3];
        this.frame[j] = u[6 * i + 4];
        this.cam[j] = u[6 * i + 5];
        if (z < this.zMin) { this.zMin = z; rangeChanged = true; }
        if (z > this.zMax) { this.zMax = z; rangeChanged = true; }
      }
      this.n += count;
      stats.pointsReceived = this.n;
      if (this.mode === 'error' && (this.n > 1.2 * (this.errScaleAt || 0))) rangeChanged = true;
      if (rangeChanged) {
        this.requestRecolour();
      }
      this.colour(start, this.n);
      const pa = this.geometry.attributes.position, ca = this.geometry.attributes.color;
      pa.updateRange.offset = 3 * start; pa.updateRange.count = 3 * count;
      ca.updateRange.offset = 3 * start; ca.updateRange.count = 3 * count;
      pa.needsUpdate = true; ca.needsUpdate = true;
      this.geometry.setDrawRange(0, this.n);
      this.dirty = true;
      if (!this.fitted) this.fit();
      if (this.highlightFrame >= 0) this.setHighlight(this.highlightFrame);
      return count;
    }

    // Recolours every point, at most four times a second while points stream in.
    requestRecolour() {
      if (this.recolourPending) return;
      this.recolourPending = true;
      const wait = Math.max(0, 250 - (performance.now() - this.lastRecolour));
      setTimeout(() => {
        this.recolourPending = false;
        this.lastRecolour = performance.now();
        if (this.mode === 'error') this.updateErrorScale();
        this.colour(0, this.n);
        const ca = this.geometry.attributes.color;
        ca.updateRange.offset = 0; ca.updateRange.count = 3 * this.n;
        ca.needsUpdate = true;
        this.dirty = true;
        this.updateLegend();
      }, wait);
    }

    updateErrorScale() {
      // The 99th percentile of |error| over up to 20 000 points, at least 0.1 um.
      const step = Math.max(1, Math.floor(this.n / 20000)), a = [];
      for (let i = 0; i < this.n; i += step) if (isFinite(this.err[i])) a.push(Math.abs(this.err[i]));
      a.sort((x, y) => x - y);
      this.errScale = Math.max(1e-4, a.length ? a[Math.floor(0.99 * (a.length - 1))] : 1e-4);
      this.errScaleAt = this.n;
    }

    colour(from, to) {
      const span = this.zMax > this.zMin ? this.zMax - this.zMin : 1;
      for (let j = from; j < to; j++) {
        let c;
        if (this.mode === 'height') c = viridis((this.pos[3 * j + 2] - this.zMin) / span);
        else if (this.mode === 'error') c = isFinite(this.err[j]) ? diverging(this.err[j] / this.errScale) : [1, 0, 1];
        else c = CAMERA_COLOURS[this.cam[j] % CAMERA_COLOURS.length];
        this.col[3 * j] = c[0]; this.col[3 * j + 1] = c[1]; this.col[3 * j + 2] = c[2];
      }
    }

    setMode(mode) {
      this.mode = mode;
      if (mode === 'error') this.updateErrorScale();
      this.lastRecolour = 0;
      this.requestRecolour();
    }

    updateLegend() {
      const legend = document.getElementById('legend');
      if (!legend) return;
      legend.innerHTML = '';
      if (this.mode === 'height') {
        const stops = VIRIDIS.map((c) => `rgb(${c})`).join(',');
        el('span', {text: `z ${fmt(this.zMin, 1)}`}, legend);
        el('span', {class: 'bar', style: `background: linear-gradient(to right, ${stops})`}, legend);
        el('span', {text: `${fmt(this.zMax, 1)} mm`}, legend);
      } else if (this.mode === 'error') {
        el('span', {text: `error -${this.errScale.toPrecision(2)}`}, legend);
        el('span', {class: 'bar', style: 'background: linear-gradient(to right, rgb(0,0,255), #fff, rgb(255,0,0))'}, legend);
        el('span', {text: `+${this.errScale.toPrecision(2)} mm (+: behind the surface; magenta: no surface)`}, legend);
      } else {
        const names = this.info.camera_names || [];
        CAMERA_COLOURS.slice(0, this.info.cameras || 2).forEach((c, k) => {
          const s = el('span', {}, legend);
          el('span', {class: 'swatch', style: `background:${css(c)}`}, s);
          s.appendChild(document.createTextNode(names[k] || `camera ${k}`));
        });
      }
    }

    // Points of `frame` drawn larger in magenta; returns how many.
    setHighlight(frame) {
      this.highlightFrame = frame;
      const pts = [];
      if (frame >= 0) for (let j = 0; j < this.n; j++) if (this.frame[j] === frame) pts.push(this.pos[3 * j], this.pos[3 * j + 1], this.pos[3 * j + 2]);
      this.hlGeometry.dispose();
      this.hlGeometry.setAttribute('position', new THREE.Float32BufferAttribute(pts, 3));
      stats.highlighted = pts.length / 3;
      this.dirty = true;
      return stats.highlighted;
    }

    // Frames the cloud and, in the live view and `view` (withPath), the probe's path above it.
    fit() {
      const box = new THREE.Box3();
      for (let j = 0; j < this.n; j += Math.max(1, Math.floor(this.n / 5000)))
        box.expandByPoint(new THREE.Vector3(this.pos[3 * j], this.pos[3 * j + 1], this.pos[3 * j + 2]));
      const withPath = this.pathFrames && this.pathFrames.length && (this.info.fitPath || !this.n);
      if (withPath) {
        this.pathFrames.forEach((f) => box.expandByPoint(new THREE.Vector3(f[0], f[1], f[2])));
        // The part lies about the middle of the measuring range below the laser origins.
        const lz = this.info.laser || {};
        box.expandByPoint(box.min.clone().setZ(box.min.z - ((lz.near_mm || 71) + (lz.far_mm || 242)) / 2));
      }
      if (box.isEmpty()) return;
      // Framed for good once the path is known (a live scan) or enough points are (a report).
      this.fitted = withPath || this.n > 200;
      // From the front (-y), a little from the left and above, far enough for the box's bounding
      // sphere to fit the narrower of the two fields of view.
      const c = box.getCenter(new THREE.Vector3()), size = Math.max(40, box.getSize(new THREE.Vector3()).length());
      const half = Math.min(this.camera.fov / 2, (Math.atan(Math.tan((this.camera.fov * Math.PI) / 360) * this.camera.aspect) * 180) / Math.PI);
      const distance = (0.5 * size) / Math.sin((half * Math.PI) / 180);
      const dir = new THREE.Vector3(-0.3, -1, 0.5).normalize();
      this.controls.target.copy(c);
      this.camera.position.copy(c).addScaledVector(dir, distance);
      this.camera.far = 20 * size;
      this.camera.updateProjectionMatrix();
      this.controls.update();
    }

    // Lit pixels of a fresh render (the tests' "canvas is not blank").
    litPixels() {
      this.renderer.render(this.scene, this.camera);
      const gl = this.renderer.getContext();
      const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
      const px = new Uint8Array(w * h * 4);
      gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
      let lit = 0;
      for (let i = 0; i < px.length; i += 4) if (Math.abs(px[i] - 0x1b) + Math.abs(px[i + 1] - 0x1f) + Math.abs(px[i + 2] - 0x24) > 30) lit++;
      return lit;
    }
  }

  // ---------------------------------------------------------------- one camera's image
  // The image the extractor saw with the extracted stripe over it (red), and beside it the truth:
  // the true stripe per column coloured by its flag, the extracted one over it, and the residual.
  class ImagePanel {
    constructor(parent, camera, name) {
      this.camera = camera;
      this.box = el('div', {class: 'box camera'}, parent);
      el('h2', {text: `${name || 'camera ' + camera}: image and extracted stripe`}, this.box);
      this.image = el('canvas', {id: `image-${camera}`, width: 480, height: 64}, this.box);
      el('div', {class: 'caption', text: 'truth (green: valid, grey: not measurable) and extracted (red)'}, this.box);
      this.truth = el('canvas', {id: `truth-${camera}`, width: 480, height: 64}, this.box);
      this.caption = el('div', {class: 'caption', text: 'waiting for an image'}, this.box);
      stats.stripe[camera] = 0;
    }

    // profile: web/page_data.h ImageProfile JSON; src: the image's URL (or data: URI).
    show(profile, src) {
      const img = new Image();
      img.onload = () => this.draw(profile, img);
      img.onerror = () => { this.caption.textContent = `image ${profile.image}: not available`; };
      img.src = src;
    }

    draw(p, img) {
      const scale = 2, w = img.width, h = img.height;
      for (const c of [this.image, this.truth]) { c.width = w * scale; c.height = h * scale; }
      const g = this.image.getContext('2d');
      g.imageSmoothingEnabled = false;
      g.drawImage(img, 0, 0, w * scale, h * scale);
      const t = this.truth.getContext('2d');
      t.fillStyle = '#000'; t.fillRect(0, 0, w * scale, h * scale);
      const y = (v) => (v - p.first_row + 0.5) * scale;
      let valid = 0, matched = 0, sum2 = 0, falseDet = 0, missed = 0;
      const truth = p.truth_rows || [], flags = p.truth_flags || [];
      for (let u = 0; u < truth.length; u++) {
        if (truth[u] === null) continue;
        t.fillStyle = flags[u] === 0 ? '#3c3' : '#777';
        t.fillRect(u * scale, y(truth[u]) - 1, scale, 3);
      }
      g.fillStyle = '#ff0000'; t.fillStyle = '#ff0000';
      for (let u = 0; u < p.rows.length; u++) {
        const v = p.rows[u], hasTruth = truth.length && flags[u] === 0;
        if (v !== null) {
          valid++;
          g.fillRect(u * scale, y(v) - 1, scale, 2);
          t.fillRect(u * scale, y(v) - 1, scale, 2);
          if (hasTruth) { matched++; sum2 += (v - truth[u]) ** 2; } else if (truth.length) falseDet++;
        } else if (hasTruth) missed++;
      }
      stats.stripe[this.camera] = valid;
      let text = `frame ${p.frame}, rows ${p.first_row}-${p.last_row}: stripe in ${valid} of ${p.rows.length} columns`;
      if (truth.length) text += `; against the truth: rms ${fmt(Math.sqrt(sum2 / Math.max(1, matched)), 4)} px over ${matched}, ${falseDet} where the truth has none, ${missed} missed`;
      this.caption.textContent = text + ' (display: square root of intensity)';
    }

    redPixels() {
      const g = this.image.getContext('2d');
      const d = g.getImageData(0, 0, this.image.width, this.image.height).data;
      let n = 0;
      for (let i = 0; i < d.length; i += 4) if (d[i] === 255 && d[i + 1] === 0 && d[i + 2] === 0) n++;
      return n;
    }
  }

  // ---------------------------------------------------------------- side panels
  function showPose(f, info) {
    const pose = document.getElementById('pose');
    if (!f || !pose) return;
    pose.textContent = `frame ${f.index}${f.scan ? ' of ' + f.scan : ''}, pass ${f.pass}, t = ${fmt(f.time_s, 3)} s; ` +
        `laser origin (${fmt(f.p[0], 1)}, ${fmt(f.p[1], 1)}, ${fmt(f.p[2], 1)}) mm`;
    const table = document.getElementById('joints');
    table.innerHTML = '';
    if (f.joints) {
      const head = el('tr', {}, table), row = el('tr', {}, table);
      f.joints.forEach((q, k) => { el('td', {text: `J${k + 1}`}, head); el('td', {text: `${fmt(q, 2)}\u00b0`}, row); });
    } else if (info && !info.robot) {
      el('tr', {}, table).appendChild(el('td', {text: 'no robot: the probe moves alone'}));
    }
  }

  function showNotes(notes) {
    const ul = document.getElementById('notes');
    if (!ul || ul.childElementCount === notes.length) return;
    ul.innerHTML = '';
    if (!notes.length) el('li', {text: 'none'}, ul);
    notes.forEach((n) => el('li', {text: n}, ul));
  }

  // ---------------------------------------------------------------- served pages (live, view)
  async function getJSON(url) {
    const r = await fetch(url, {cache: 'no-store'});
    if (!r.ok) throw new Error(`${url}: ${r.status}`);
    return r.json();
  }

  povscan.startServerApp = async function () {
    const info = await getJSON('api/info');
    info.fitPath = true;
    povscan.info = info;
    document.title = `povscan ${info.mode}: ${info.title}`;
    document.getElementById('title').textContent = `povscan ${info.mode === 'live' ? 'live' : 'view'}: ${info.title}`;
    const cloud = (povscan.cloud = new CloudView(document.getElementById('cloud'), info));
    const panels = (povscan.panels = []);
    for (let c = 0; c < info.cameras; c++) panels.push(new ImagePanel(document.getElementById('cameras'), c, (info.camera_names || [])[c]));
    document.getElementById('colour-mode').onchange = (e) => cloud.setMode(e.target.value);
    document.getElementById('fit').onclick = () => cloud.fit();
    cloud.updateLegend();

    let generation = -1, from = 0, pulling = false, want = 0, pathVersion = -1;
    let coverageVersion = -1, lastState = null;
    const shown = [];
    async function pullPoints() {
      if (pulling) return;
      pulling = true;
      try {
        while (from < want) {
          const r = await fetch(`api/points?from=${from}&generation=${generation}`, {cache: 'no-store'});
          if (!r.ok) break;
          const gen = Number(r.headers.get('X-Points-Generation'));
          if (gen !== generation) { generation = gen; from = 0; cloud.reset(); continue; }
          const n = cloud.append(await r.arrayBuffer());
          from += n;
          want = Math.max(want, Number(r.headers.get('X-Points-Total')));
          document.getElementById('points-received').textContent = from.toLocaleString('en');
          if (n === 0) break;
        }
      } finally { pulling = false; }
      if (lastState && lastState.status === 'done' && from >= lastState.display.points) stats.done = true;
    }
    async function pullLatest(c, latest) {
      if (shown[c] === latest.image || panels[c].loading) return;
      panels[c].loading = true;
      try {
        const url = info.mode === 'live' ? `api/latest?camera=${c}` : `api/profile?image=${latest.image}`;
        const p = await getJSON(url);
        shown[c] = p.image;
        panels[c].show(p, `api/image?image=${p.image}`);
      } catch (e) { /* replaced by a newer image meanwhile: the next state brings it */ }
      finally { panels[c].loading = false; }
    }

    function onState(s) {
      povscan.state = s;
      stats.status = s.status;
      const status = document.getElementById('status');
      status.textContent = s.status + (s.scan ? `: ${s.scan}` : '');
      status.className = 'status ' + s.status;
      const pct = s.images_total ? (100 * s.images_done) / s.images_total : 0;
      document.getElementById('progress-bar').style.width = `${pct}%`;
      document.getElementById('progress-text').textContent =
          `${s.images_done}/${s.images_total} images, ${s.points.toLocaleString('en')} points` +
          (s.coverage ? `, coverage ${fmt(100 * s.coverage.fraction, 1)} %` : '') +
          (info.mode === 'live' ? `, ${fmt(s.elapsed_s, 1)} s` : '');
      document.getElementById('points-note').textContent = s.display.stride > 1 ? ` (every ${s.display.stride}th point of ${s.points.toLocaleString('en')}; the PLY has all)` : '';
      if (s.display.generation !== generation && generation !== -1) { generation = s.display.generation; from = 0; cloud.reset(); }
      if (generation === -1) generation = s.display.generation;
      want = s.display.points;
      lastState = s;
      pullPoints();
      if (s.path_version !== pathVersion) {
        pathVersion = s.path_version;
        getJSON('api/path').then((p) => { cloud.setPath(p.frames); cloud.setPathProgress(s.frame ? s.frame.global : -1); });
      }
      if (s.frame && info.mode === 'live') { cloud.setPose(s.frame.p, s.frame.R); cloud.setPathProgress(s.frame.global); showPose(s.frame, info); }
      if (info.mode === 'live') (s.latest || []).forEach((l) => l && pullLatest(l.camera, l));
      if (s.coverage && s.coverage.version !== coverageVersion) {
        coverageVersion = s.coverage.version;
        document.getElementById('coverage').src = `api/coverage.png?v=${coverageVersion}`;
      }
      showNotes(s.notes || []);
    }

    const es = new EventSource('api/events');
    povscan.events = es;
    es.addEventListener('state', (e) => onState(JSON.parse(e.data)));
    es.onerror = () => {
      const status = document.getElementById('status');
      status.textContent = stats.done ? 'done (server closed)' : 'disconnected: retrying';
      status.className = 'status disconnected';
    };
    if (info.mode === 'view') startSlider(info, cloud, panels);
  };

  // The frame slider of `povscan view`: a frame's pose, images, stripes and points.
  function startSlider(info, cloud, panels) {
    document.getElementById('frame-controls').hidden = false;
    const slider = document.getElementById('frame-slider');
    slider.max = Math.max(0, info.frames - 1);
    let timer = null, current = -1;
    async function go(f) {
      f = Math.max(0, Math.min(info.frames - 1, f));
      slider.value = f;
      if (f === current) return;
      current = f;
      const fr = await getJSON(`api/frame?index=${f}`);
      if (current !== f) return;
      cloud.setPose(fr.p, fr.R);
      cloud.setPathProgress(f);
      showPose(fr, info);
      const n = cloud.setHighlight(f);
      document.getElementById('frame-text').textContent = `frame ${f} of ${info.frames}: ${n} points highlighted (magenta), ${fr.points} in the cloud`;
      stats.frame = f;
      stats.framePoints = fr.points;
      for (const id of fr.images) {
        const p = await getJSON(`api/profile?image=${id}`);
        if (panels[p.camera]) panels[p.camera].show(p, `api/image?image=${id}`);
      }
    }
    povscan.goToFrame = go;
    slider.oninput = () => { clearTimeout(timer); timer = setTimeout(() => go(Number(slider.value)), 60); };
    document.getElementById('prev').onclick = () => go(current - 1);
    document.getElementById('next').onclick = () => go(current + 1);
    window.addEventListener('keydown', (e) => {
      if (e.key === 'ArrowLeft') go(current - 1);
      if (e.key === 'ArrowRight') go(current + 1);
    });
    go(Math.floor(info.frames / 2));
  }

  // ---------------------------------------------------------------- the report
  function decodeBase64(b64) {
    const s = atob(b64), out = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
    return out.buffer;
  }

  // data: report/html_report.h's inlined JSON: {info, points (base64 records), path, samples}.
  povscan.startReport = function (data) {
    const info = data.info || {};
    const box = document.getElementById('cloud');
    if (box && data.points) {
      const cloud = (povscan.cloud = new CloudView(box, info));
      if (data.path && data.path.length) cloud.setPath(data.path);
      cloud.append(decodeBase64(data.points));
      cloud.fit();
      const sel = document.getElementById('colour-mode');
      if (sel) sel.onchange = (e) => cloud.setMode(e.target.value);
      const fit = document.getElementById('fit');
      if (fit) fit.onclick = () => cloud.fit();
      cloud.updateLegend();
    }
    const samples = document.getElementById('samples');
    povscan.panels = [];
    (data.samples || []).forEach((s, k) => {
      const panel = new ImagePanel(samples, k, s.label);
      panel.show(s.profile, s.image);
      povscan.panels.push(panel);
    });
    stats.done = true;
  };

  // ---------------------------------------------------------------- measurement hooks
  povscan.litPixels = () => (povscan.cloud ? povscan.cloud.litPixels() : 0);
  povscan.redPixels = (c) => (povscan.panels && povscan.panels[c] ? povscan.panels[c].redPixels() : 0);
  // Frames drawn per second over `seconds` while the view turns (requestAnimationFrame count).
  povscan.measureFps = function (seconds) {
    const cloud = povscan.cloud;
    cloud.controls.autoRotate = true;
    cloud.controls.autoRotateSpeed = 6;
    const f0 = cloud.frameCount, t0 = performance.now();
    return new Promise((resolve) => setTimeout(() => {
      cloud.controls.autoRotate = false;
      resolve((1000 * (cloud.frameCount - f0)) / (performance.now() - t0));
    }, 1000 * seconds));
  };
  // Adds n synthetic points (a wavy 200 x 150 mm surface) for frame-rate measurements.
  povscan.addSyntheticPoints = function (n) {
    const buf = new ArrayBuffer(24 * n), f = new Float32Array(buf), u = new Uint32Array(buf);
    for (let i = 0; i < n; i++) {
      const x = -100 + 200 * Math.random(), y = -75 + 150 * Math.random();
      f[6 * i] = x; f[6 * i + 1] = y; f[6 * i + 2] = 10 * Math.sin(x / 15) * Math.cos(y / 20);
      f[6 * i + 3] = 0; u[6 * i + 4] = 0; u[6 * i + 5] = i & 1;
    }
    povscan.cloud.append(buf);
    return povscan.cloud.n;
  };
})();
