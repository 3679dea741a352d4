"""The page that :func:`origami_fpm.view.view` fills in: HTML, CSS and the player's JavaScript.

The placeholders ``@@TITLE@@``, ``@@CAPTION@@``, ``@@DATA@@`` and ``@@OPTIONS@@`` are replaced
by ``view()`` (the data as JSON inside a ``<script type="application/json">``). The player draws
the panels with WebGL 1 (one shader: flat-shaded triangles and their edges), the energy history
on a 2D canvas, and inflates the float32 frame blobs with the browser's ``DecompressionStream``:
no library, no network.
"""

PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>@@TITLE@@</title>
<style>
  body { font-family: system-ui, "DejaVu Sans", sans-serif; margin: 0; color: #222; background: #fff; }
  header { padding: 8px 14px 4px; }
  h1 { font-size: 17px; margin: 0 0 4px; }
  #caption { font-size: 12.5px; color: #444; margin: 0; line-height: 1.45; }
  main { display: flex; gap: 10px; padding: 0 10px; }
  #sheet { flex: 3 1 0; min-width: 320px; height: 560px; border: 1px solid #ddd; position: relative; }
  #sheet canvas { width: 100%; height: 100%; display: block; cursor: grab; touch-action: none; }
  #hint { position: absolute; left: 8px; bottom: 6px; font-size: 11.5px; color: #777; pointer-events: none; }
  aside { flex: 2 1 0; min-width: 260px; display: flex; flex-direction: column; }
  #energy { width: 100%; height: 330px; cursor: crosshair; }
  #series, #legend { font-size: 12px; padding: 4px 2px; line-height: 1.6; }
  .swatch { display: inline-block; width: 14px; height: 14px; vertical-align: -2px; margin: 0 4px 0 10px; border: 1px solid #888; }
  .line { display: inline-block; width: 18px; height: 3px; vertical-align: 3px; margin: 0 4px 0 10px; }
  .bar { height: 14px; border: 1px solid #888; margin: 4px 0 2px; }
  .ends { display: flex; justify-content: space-between; }
  #controls { display: flex; align-items: center; gap: 10px; padding: 8px 14px; font-size: 13px; flex-wrap: wrap; }
  #scrub { flex: 1 1 240px; }
  #clock { font-variant-numeric: tabular-nums; min-width: 170px; }
  button { font-size: 13px; min-width: 64px; }
  #nogl { padding: 40px; color: #a00; }
</style>
</head>
<body>
<header><h1>@@TITLE@@</h1><p id="caption">@@CAPTION@@</p></header>
<div id="controls">
  <button id="play" type="button">Play</button>
  <input id="scrub" type="range" min="0" max="0" step="1" value="0" aria-label="frame">
  <span id="clock"></span>
  <label>speed <select id="speed">
    <option value="0.25">0.25x</option><option value="0.5">0.5x</option><option value="1" selected>1x</option>
    <option value="2">2x</option><option value="4">4x</option></select></label>
  <label>colour by <select id="colour">@@OPTIONS@@</select></label>
</div>
<main>
  <div id="sheet"><canvas id="gl"></canvas>
    <div id="hint">drag: orbit · shift-drag or right-drag: pan · wheel: zoom · double-click: reset · axes x red, y green, z blue</div></div>
  <aside><canvas id="energy"></canvas><div id="series"></div><div id="legend"></div></aside>
</main>
<script type="application/json" id="view-data">@@DATA@@</script>
<script>
"use strict";
(async function () {
  // What a test or the console can read: the frame shown, its simulated time (s), the colouring
  // drawn, whether the first draw is done and when (ms since navigation started), and the time
  // of each stage of the start.
  const view = (window.origamiView = { ready: false, frame: -1, time: null, mode: null, readyMs: null, frames: 0, marks: {} });
  const mark = (name) => { view.marks[name] = performance.now(); };
  mark("start");
  const D = JSON.parse(document.getElementById("view-data").textContent);

  function bytes(b64) {
    const s = atob(b64);
    const u = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) u[i] = s.charCodeAt(i);
    return u;
  }
  async function inflate(u) {
    const stream = new Blob([u]).stream().pipeThrough(new DecompressionStream("deflate"));
    return new Uint8Array(await new Response(stream).arrayBuffer());
  }
  // A float32 blob as view.py's encode_f32 writes it: little-endian, the bits of each row (along
  // the first axis) XORed with the row before, the bytes split into four planes, deflated, base64.
  async function floats(a) {
    let u = bytes(a.b64);
    if (a.deflate) u = await inflate(u);
    const n = u.length / 4;
    const out = new Uint8Array(u.length);
    if (a.shuffle) {
      for (let b = 0; b < 4; b++) for (let i = 0; i < n; i++) out[4 * i + b] = u[b * n + i];
    } else {
      out.set(u);
    }
    if (a.xor) {
      const w = new Uint32Array(out.buffer);
      const row = a.shape.slice(1).reduce((p, q) => p * q, 1);
      for (let i = row; i < n; i++) w[i] ^= w[i - row];
    }
    return new Float32Array(out.buffer);
  }

  const F = D.time.length, N = D.particles, P = D.panels.length;
  view.frames = F;
  // (frames, 3, particles) positions, mm.
  const pos = await floats(D.positions);
  for (let i = 0; i < pos.length; i++) pos[i] *= 1e3;
  let ref = null;
  if (D.reference) {
    ref = await floats(D.reference.positions);
    for (let i = 0; i < ref.length; i++) ref[i] *= 1e3;
  }
  // Per-frame fields on their sources (Y creases, top-surface vertices): (frames, sources).
  for (const name of Object.keys(D.fields)) D.fields[name].data = await floats(D.fields[name].values);
  mark("decoded");

  // -- colours --------------------------------------------------------------------------------
  const GREY = [0.78, 0.78, 0.78];
  const hex = (h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16) / 255);
  const SCALES = {
    viridis: [[68, 1, 84], [72, 40, 120], [62, 74, 137], [49, 104, 142], [38, 130, 142], [31, 158, 137], [53, 183, 121], [109, 205, 89], [180, 222, 44], [253, 231, 37]],
    diverging: [[59, 76, 192], [124, 159, 249], [192, 212, 245], [242, 242, 242], [245, 196, 173], [238, 132, 104], [180, 4, 38]],
  };
  function ramp(stops, s) {
    const x = Math.max(0, Math.min(1, s)) * (stops.length - 1), k = Math.min(Math.floor(x), stops.length - 2), w = x - k;
    return [0, 1, 2].map((j) => (stops[k][j] * (1 - w) + stops[k + 1][j] * w) / 255);
  }
  const css = (stops) => "linear-gradient(to right, " + stops.map((c) => "rgb(" + c.join(",") + ")").join(", ") + ")";
  const TOP = hex("#4a90d9"), TUCK = hex("#f2c14e");
  const palette = D.tuck_palette.map(hex);
  // (panels) RGB of each panel in colouring `mode` at frame f.
  function panelColours(mode, f) {
    if (mode === "kind") return D.panel_tuck.map((t) => (t >= 0 ? TUCK : TOP));
    if (mode === "tuck") return D.panel_tuck.map((t) => (t >= 0 ? palette[t % palette.length] : GREY));
    const fld = D.fields[mode], S = fld.sources, lo = fld.range[0], hi = fld.range[1], stops = SCALES[fld.scale];
    const out = new Array(P);
    for (let p = 0; p < P; p++) {
      let sum = 0, n = 0;
      for (let q = fld.offsets[p]; q < fld.offsets[p + 1]; q++) {
        const v = fld.data[f * S + fld.index[q]];
        if (Number.isFinite(v)) { sum += v; n++; }
      }
      out[p] = n === 0 ? GREY : ramp(stops, hi > lo ? (sum / n - lo) / (hi - lo) : 0.5);
    }
    return out;
  }
  function legend(mode) {
    const el = document.getElementById("legend");
    legendOf(mode, el);
    if (D.reference) el.innerHTML += '<div><span class="swatch" style="background:rgba(115,115,115,0.35);margin-left:0"></span>' +
      D.reference.label.replace(/[&<>"]/g, (c) => "&#" + c.charCodeAt(0) + ";") + " (translucent)</div>";
  }
  function legendOf(mode, el) {
    const sw = (c) => '<span class="swatch" style="background:rgb(' + c.map((v) => Math.round(v * 255)).join(",") + ')"></span>';
    if (mode === "kind") { el.innerHTML = sw(TOP) + "top triangles" + sw(TUCK) + "tuck panels"; return; }
    if (mode === "tuck") { el.innerHTML = "one colour per tuck; top triangles grey"; return; }
    const fld = D.fields[mode];
    el.innerHTML = "<div>" + fld.label + "</div>" + '<div class="bar" style="background:' + css(SCALES[fld.scale]) + '"></div>' +
      '<div class="ends"><span>' + fld.range[0].toPrecision(3) + "</span><span>" + fld.range[1].toPrecision(3) + "</span></div>" +
      "<div>" + sw(GREY).replace("margin: 0 4px 0 10px", "") + fld.none + "</div>";
  }

  // -- the 3D view: WebGL 1 ---------------------------------------------------------------------
  const canvas = document.getElementById("gl");
  const gl = canvas.getContext("webgl", { antialias: true, preserveDrawingBuffer: true });
  if (!gl) {
    document.getElementById("sheet").innerHTML = '<p id="nogl">WebGL is not available in this browser: the 3D view needs it.</p>';
    return;
  }
  const VS = "attribute vec3 a_pos; attribute vec3 a_nrm; attribute vec4 a_col; uniform mat4 u_view; uniform mat4 u_proj;" +
    "varying vec3 v_nrm; varying vec4 v_col;" +
    "void main() { v_nrm = mat3(u_view) * a_nrm; v_col = a_col; gl_Position = u_proj * u_view * vec4(a_pos, 1.0); }";
  // Two-sided lighting from a light near the eye; a zero normal (edges, axes) is unlit.
  const FS = "precision mediump float; varying vec3 v_nrm; varying vec4 v_col;" +
    "void main() { float l = length(v_nrm); float s = 1.0;" +
    " if (l > 0.0) { vec3 n = v_nrm / l; s = 0.42 + 0.58 * abs(dot(n, normalize(vec3(0.35, 0.45, 1.0)))); }" +
    " gl_FragColor = vec4(v_col.rgb * s, v_col.a); }";
  function shader(type, src) {
    const s = gl.createShader(type);
    gl.shaderSource(s, src);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error("shader: " + gl.getShaderInfoLog(s));
    return s;
  }
  const prog = gl.createProgram();
  gl.attachShader(prog, shader(gl.VERTEX_SHADER, VS));
  gl.attachShader(prog, shader(gl.FRAGMENT_SHADER, FS));
  gl.linkProgram(prog);
  if (!gl.getProgramParameter(prog, gl.LINK_STATUS)) throw new Error("program: " + gl.getProgramInfoLog(prog));
  gl.useProgram(prog);
  const loc = { pos: gl.getAttribLocation(prog, "a_pos"), nrm: gl.getAttribLocation(prog, "a_nrm"), col: gl.getAttribLocation(prog, "a_col"),
    view: gl.getUniformLocation(prog, "u_view"), proj: gl.getUniformLocation(prog, "u_proj") };

  // A batch of vertices: (vertices, 3) positions and normals, (vertices, 4) colours.
  function batch(count, mode) {
    const b = { count, mode, pos: new Float32Array(3 * count), nrm: new Float32Array(3 * count), col: new Float32Array(4 * count),
      buf: { pos: gl.createBuffer(), nrm: gl.createBuffer(), col: gl.createBuffer() } };
    b.upload = (which) => { gl.bindBuffer(gl.ARRAY_BUFFER, b.buf[which]); gl.bufferData(gl.ARRAY_BUFFER, b[which], gl.DYNAMIC_DRAW); };
    b.draw = () => {
      for (const [k, n] of [["pos", 3], ["nrm", 3], ["col", 4]]) {
        gl.bindBuffer(gl.ARRAY_BUFFER, b.buf[k]);
        gl.enableVertexAttribArray(loc[k]);
        gl.vertexAttribPointer(loc[k], n, gl.FLOAT, false, 0, 0);
      }
      gl.drawArrays(b.mode, 0, b.count);
    };
    return b;
  }
  // Unique panel edges, for the outlines.
  const edges = [];
  {
    const seen = new Set();
    for (const [a, b, c] of D.panels) for (const [u, v] of [[a, b], [b, c], [c, a]]) {
      const key = u < v ? u * N + v : v * N + u;
      if (!seen.has(key)) { seen.add(key); edges.push(u, v); }
    }
  }
  const tris = batch(3 * P, gl.TRIANGLES), lines = batch(edges.length, gl.LINES);
  for (let i = 0; i < lines.count; i++) lines.col.set([0.15, 0.15, 0.2, 0.55], 4 * i);
  lines.upload("nrm"); lines.upload("col");
  // (x, y, z) of particle q in a (3, particles) block `src` at offset `o`.
  function fill(b, src, o, list, normals) {
    const p = b.pos;
    for (let v = 0; v < list.length; v++) {
      const q = list[v];
      p[3 * v] = src[o + q]; p[3 * v + 1] = src[o + N + q]; p[3 * v + 2] = src[o + 2 * N + q];
    }
    if (normals) {
      const n = b.nrm;
      for (let t = 0; t < list.length; t += 3) {
        const i = 3 * t;
        const ux = p[i + 3] - p[i], uy = p[i + 4] - p[i + 1], uz = p[i + 5] - p[i + 2];
        const wx = p[i + 6] - p[i], wy = p[i + 7] - p[i + 1], wz = p[i + 8] - p[i + 2];
        let nx = uy * wz - uz * wy, ny = uz * wx - ux * wz, nz = ux * wy - uy * wx;
        const l = Math.hypot(nx, ny, nz) || 1;
        nx /= l; ny /= l; nz /= l;
        for (let k = 0; k < 3; k++) { n[i + 3 * k] = nx; n[i + 3 * k + 1] = ny; n[i + 3 * k + 2] = nz; }
      }
      b.upload("nrm");
    }
    b.upload("pos");
  }
  const corners = D.panels.flat();
  let refTris = null;
  if (ref) {
    refTris = batch(3 * P, gl.TRIANGLES);
    fill(refTris, ref, 0, corners, true);
    for (let i = 0; i < refTris.count; i++) refTris.col.set([0.45, 0.45, 0.45, 0.3], 4 * i);
    refTris.upload("col");
  }
  // The axes: from the lower corner of the bounds, a fifth of the largest span long.
  const B = D.bounds, span = [0, 1, 2].map((c) => Math.max(B[1][c] - B[0][c], 1e-6)), size = Math.max(...span);
  const centre = [0, 1, 2].map((c) => (B[0][c] + B[1][c]) / 2);
  const axes = batch(6, gl.LINES);
  for (let c = 0; c < 3; c++) {
    const a = B[0].slice(), b = B[0].slice();
    b[c] += size / 5;
    axes.pos.set(a, 6 * c); axes.pos.set(b, 6 * c + 3);
    const col = [0, 0, 0, 1]; col[c] = 0.8;
    axes.col.set(col, 8 * c); axes.col.set(col, 8 * c + 4);
  }
  axes.upload("pos"); axes.upload("nrm"); axes.upload("col");

  // The camera: orbits `target` at `dist`, z up; azimuth and elevation in radians.
  const home = { az: -0.95, el: 0.55, dist: 2.1 * size, target: centre.slice() };
  const cam = { ...home, target: home.target.slice() };
  function lookAt() {
    const ce = Math.cos(cam.el), eye = [cam.target[0] + cam.dist * ce * Math.cos(cam.az), cam.target[1] + cam.dist * ce * Math.sin(cam.az), cam.target[2] + cam.dist * Math.sin(cam.el)];
    const f = [0, 1, 2].map((i) => cam.target[i] - eye[i]), fl = Math.hypot(...f);
    for (let i = 0; i < 3; i++) f[i] /= fl;
    let s = [f[1], -f[0], 0];
    const sl = Math.hypot(...s) || 1;
    s = s.map((v) => v / sl);
    const u = [s[1] * f[2] - s[2] * f[1], s[2] * f[0] - s[0] * f[2], s[0] * f[1] - s[1] * f[0]];
    const dot = (a) => a[0] * eye[0] + a[1] * eye[1] + a[2] * eye[2];
    return { m: new Float32Array([s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0, -dot(s), -dot(u), dot(f), 1]), s, u };
  }
  function perspective(aspect) {
    const t = 1 / Math.tan((30 * Math.PI) / 360), near = cam.dist / 50, far = cam.dist * 50;
    return new Float32Array([t / aspect, 0, 0, 0, 0, t, 0, 0, 0, 0, (far + near) / (near - far), -1, 0, 0, (2 * far * near) / (near - far), 0]);
  }
  let pending = false;
  function render() {
    const w = Math.round(canvas.clientWidth * devicePixelRatio), h = Math.round(canvas.clientHeight * devicePixelRatio);
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, w, h);
    gl.clearColor(1, 1, 1, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.enable(gl.BLEND);
    gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
    gl.uniformMatrix4fv(loc.view, false, lookAt().m);
    gl.uniformMatrix4fv(loc.proj, false, perspective(w / Math.max(h, 1)));
    // Panels pushed back a little, so that their outlines stay in front of them.
    gl.enable(gl.POLYGON_OFFSET_FILL);
    gl.polygonOffset(1, 1);
    tris.draw();
    gl.disable(gl.POLYGON_OFFSET_FILL);
    lines.draw();
    axes.draw();
    if (refTris) { gl.depthMask(false); refTris.draw(); gl.depthMask(true); }
  }
  const redraw = () => { if (!pending) { pending = true; requestAnimationFrame(() => { pending = false; render(); }); } };

  // Orbit (drag), pan (shift-drag, right-drag), zoom (wheel), reset (double-click).
  let drag = null;
  canvas.addEventListener("contextmenu", (e) => e.preventDefault());
  canvas.addEventListener("pointerdown", (e) => {
    drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 };
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener("pointerup", () => { drag = null; });
  canvas.addEventListener("pointermove", (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.pan) {
      const { s, u } = lookAt(), k = (cam.dist * 0.54) / canvas.clientHeight;
      for (let i = 0; i < 3; i++) cam.target[i] += (-dx * s[i] + dy * u[i]) * k;
    } else {
      cam.az -= dx * 0.008;
      cam.el = Math.max(-1.55, Math.min(1.55, cam.el + dy * 0.008));
    }
    redraw();
  });
  canvas.addEventListener("wheel", (e) => { e.preventDefault(); cam.dist *= Math.exp(e.deltaY * 0.001); redraw(); }, { passive: false });
  canvas.addEventListener("dblclick", () => { Object.assign(cam, home, { target: home.target.slice() }); redraw(); });
  new ResizeObserver(redraw).observe(canvas);

  // -- the energy history: a 2D canvas --------------------------------------------------------
  const E = D.energy, LINE = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2"];
  document.getElementById("series").innerHTML = E.series.map((s, i) => '<span style="white-space:nowrap"><span class="line" style="background:' + LINE[i % LINE.length] + '"></span>' + s.name + "</span>").join(" ");
  const chart = document.getElementById("energy"), ctx = chart.getContext("2d"), M = { l: 64, r: 12, t: 10, b: 38 };
  const t0 = D.time[0], t1 = D.time[F - 1], tspan = Math.max(t1 - t0, 1e-12);
  let ylo = 0, yhi = 0;
  for (const s of E.series) for (const v of s.values) { if (v < ylo) ylo = v; if (v > yhi) yhi = v; }
  if (yhi <= ylo) yhi = ylo + 1;
  yhi += 0.04 * (yhi - ylo);
  function ticks(lo, hi) {
    if (!(hi > lo)) return [lo];
    const raw = (hi - lo) / 5, mag = Math.pow(10, Math.floor(Math.log10(raw))), step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw);
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
    return out;
  }
  let backdrop = null;
  const px = (t, w) => M.l + ((t - t0) / tspan) * (w - M.l - M.r);
  function drawChart(cursor) {
    const dpr = devicePixelRatio, w = chart.clientWidth, h = chart.clientHeight;
    if (!backdrop || backdrop.width !== Math.round(w * dpr) || backdrop.height !== Math.round(h * dpr)) {
      backdrop = document.createElement("canvas");
      backdrop.width = Math.round(w * dpr); backdrop.height = Math.round(h * dpr);
      const c = backdrop.getContext("2d");
      c.scale(dpr, dpr);
      c.fillStyle = "#fff"; c.fillRect(0, 0, w, h);
      const py = (v) => h - M.b - ((v - ylo) / (yhi - ylo)) * (h - M.t - M.b);
      c.font = "11px system-ui, sans-serif"; c.fillStyle = "#333"; c.strokeStyle = "#e5e5e5"; c.lineWidth = 1;
      c.textAlign = "center"; c.textBaseline = "top";
      for (const t of ticks(t0, t1)) { const x = px(t, w); c.beginPath(); c.moveTo(x, M.t); c.lineTo(x, h - M.b); c.stroke(); c.fillText(String(+t.toPrecision(6)), x, h - M.b + 4); }
      c.textAlign = "right"; c.textBaseline = "middle";
      for (const v of ticks(ylo, yhi)) { const y = py(v); c.beginPath(); c.moveTo(M.l, y); c.lineTo(w - M.r, y); c.stroke(); c.fillText(String(+v.toPrecision(6)), M.l - 5, y); }
      c.strokeStyle = "#888"; c.strokeRect(M.l, M.t, w - M.l - M.r, h - M.t - M.b);
      c.textAlign = "center"; c.textBaseline = "bottom"; c.fillText("t [s]", (M.l + w - M.r) / 2, h - 2);
      c.save(); c.translate(12, (M.t + h - M.b) / 2); c.rotate(-Math.PI / 2); c.textBaseline = "middle"; c.fillText("energy [J]", 0, 0); c.restore();
      E.series.forEach((s, i) => {
        c.strokeStyle = LINE[i % LINE.length]; c.lineWidth = s.width || 1.5; c.beginPath();
        s.values.forEach((v, k) => { const x = px(E.time[k], w), y = py(v); if (k) c.lineTo(x, y); else c.moveTo(x, y); });
        c.stroke();
      });
    }
    if (chart.width !== backdrop.width || chart.height !== backdrop.height) { chart.width = backdrop.width; chart.height = backdrop.height; }
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(backdrop, 0, 0);
    ctx.scale(dpr, dpr);
    const x = px(cursor, w);
    ctx.strokeStyle = "#222"; ctx.lineWidth = 1.5; ctx.setLineDash([4, 3]);
    ctx.beginPath(); ctx.moveTo(x, M.t); ctx.lineTo(x, h - M.b); ctx.stroke(); ctx.setLineDash([]);
  }

  // -- playback ---------------------------------------------------------------------------------
  const scrub = document.getElementById("scrub"), clock = document.getElementById("clock"), play = document.getElementById("play");
  scrub.max = String(F - 1);
  // The whole run in D.play_seconds of wall time at speed 1x.
  const rate = tspan / D.play_seconds;
  let mode = D.color_by, playing = false, simT = t0, last = 0, speed = 1;
  function colour(f) {
    const c = panelColours(mode, f);
    for (let p = 0; p < P; p++) for (let k = 0; k < 3; k++) { const o = 4 * (3 * p + k); tris.col[o] = c[p][0]; tris.col[o + 1] = c[p][1]; tris.col[o + 2] = c[p][2]; tris.col[o + 3] = 1; }
    tris.upload("col");
  }
  function show(f) {
    f = Math.max(0, Math.min(F - 1, f | 0));
    fill(tris, pos, 3 * f * N, corners, true);
    fill(lines, pos, 3 * f * N, edges, false);
    if ((mode !== "kind" && mode !== "tuck") || view.frame < 0) colour(f);
    render();
    drawChart(D.time[f]);
    scrub.value = String(f);
    clock.textContent = "t = " + D.time[f].toPrecision(4) + " s  (frame " + (f + 1) + "/" + F + ")";
    view.frame = f;
    view.time = D.time[f];
    view.mode = mode;
    document.body.dataset.frame = String(f);
  }
  view.show = show;
  function setPlaying(on) {
    playing = on;
    play.textContent = on ? "Pause" : "Play";
    if (on) {
      simT = view.frame >= F - 1 ? t0 : D.time[Math.max(view.frame, 0)];
      if (view.frame >= F - 1) show(0);
      last = performance.now();
      requestAnimationFrame(tick);
    }
  }
  function tick(now) {
    if (!playing) return;
    simT += ((now - last) / 1000) * rate * speed;
    last = now;
    let f = view.frame;
    while (f + 1 < F && D.time[f + 1] <= simT) f++;
    if (f !== view.frame) show(f);
    if (f >= F - 1) { setPlaying(false); return; }
    requestAnimationFrame(tick);
  }
  const seek = (t) => { let f = 0; while (f + 1 < F && D.time[f + 1] <= t) f++; return f; };
  play.addEventListener("click", () => setPlaying(!playing));
  scrub.addEventListener("input", () => { setPlaying(false); show(Number(scrub.value)); });
  document.getElementById("speed").addEventListener("change", (e) => { speed = Number(e.target.value); });
  document.getElementById("colour").addEventListener("change", (e) => { mode = e.target.value; legend(mode); colour(Math.max(view.frame, 0)); render(); view.mode = mode; });
  chart.addEventListener("click", (e) => {
    const r = chart.getBoundingClientRect(), t = t0 + ((e.clientX - r.left - M.l) / (r.width - M.l - M.r)) * tspan;
    setPlaying(false);
    show(seek(t));
  });
  new ResizeObserver(() => drawChart(D.time[Math.max(view.frame, 0)])).observe(chart);
  document.addEventListener("keydown", (e) => {
    if (e.target.tagName === "SELECT" || e.target.tagName === "INPUT") return;
    if (e.key === " ") { e.preventDefault(); setPlaying(!playing); }
    if (e.key === "ArrowRight") { setPlaying(false); show(view.frame + 1); }
    if (e.key === "ArrowLeft") { setPlaying(false); show(view.frame - 1); }
  });

  legend(mode);
  show(0);
  mark("drawn");
  // Ready once the first frame is on the screen.
  requestAnimationFrame(() => {
    view.ready = true;
    view.readyMs = performance.now();
    document.body.dataset.ready = "true";
  });
})();
</script>
</body>
</html>
"""
