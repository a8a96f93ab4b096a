// penumbra view: draws the frames the server sends and sends it camera moves. The camera is
// moved here (orbit, pan, dolly, zoom) and sent whole, at most once per animation frame; the
// server validates it, renders it and echoes it to every page.
"use strict";
(() => {
  const token = new URLSearchParams(location.search).get("token") || "";
  const canvas = document.getElementById("view");
  const ctx = canvas.getContext("2d");
  const off = document.createElement("canvas");
  const $ = (id) => document.getElementById(id);
  // What the tests and the latency benchmark read.
  const state = {
    connected: false, frames: 0, generation: 0, spp: 0, stage: "", status: null,
    notices: [], inputAt: 0, latencies: [], frameLog: [], restarts: [],
  };
  window.penumbraViewer = state;
  let camera = null;      // the camera shown (the server's)
  let pending = null;     // a camera to send at the next animation frame
  let ws = null;

  function send(msg) {
    if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(msg));
  }

  function connect() {
    ws = new WebSocket(`ws://${location.host}/ws?token=${encodeURIComponent(token)}`);
    ws.binaryType = "arraybuffer";
    ws.onopen = () => { state.connected = true; };
    ws.onclose = () => { state.connected = false; $("stats").textContent = "disconnected"; };
    ws.onmessage = (ev) => {
      if (typeof ev.data === "string") onText(JSON.parse(ev.data));
      else onFrame(ev.data);
    };
  }

  function onText(msg) {
    if (msg.type === "notice") {
      state.notices.push(msg);
      const div = document.createElement("div");
      div.className = msg.level;
      div.textContent = msg.message;
      $("notices").prepend(div);
      return;
    }
    if (msg.type !== "status") return;
    // The first status of each generation: what a restart began with.
    if (!state.status || msg.generation !== state.status.generation) state.restarts.push(msg);
    state.status = msg;
    if (!dragging && !pending) camera = msg.camera;
    syncControls(msg);
    const pct = Math.min(100, 100 * msg.saved_spp / msg.target_spp);
    $("bar").firstChild.style.width = pct + "%";
    $("stats").textContent =
      `${msg.spp} spp (${msg.saved_spp}/${msg.target_spp} saved) · ${msg.elapsed.toFixed(2)} s · ` +
      // The GPU counts no rays: its rate is in camera samples.
      (msg.mrays > 0 ? `${msg.mrays.toFixed(1)} Mrays/s` : `${msg.msamples.toFixed(2)} Msamples/s`) +
      ` · ${msg.device}`;
    $("stage-name").textContent = `${msg.stage} ${msg.width}x${msg.height}` + (msg.home ? " · file camera" : "");
    $("save-to").textContent = "saves to " + msg.save_to;
    $("pause").textContent = msg.stage === "paused" ? "resume" : "pause";
    $("camera-text").value = msg.camera_text;
  }

  function onFrame(buf) {
    const head = new DataView(buf, 0, 16);
    const w = head.getUint32(0, true), h = head.getUint32(4, true);
    const generation = head.getUint32(8, true), spp = head.getUint32(12, true);
    if (w * h * 4 + 16 !== buf.byteLength) return;
    const st = state.status;
    if (st && (canvas.width !== st.full_width || canvas.height !== st.full_height)) {
      canvas.width = st.full_width; canvas.height = st.full_height;
    }
    off.width = w; off.height = h;
    off.getContext("2d").putImageData(new ImageData(new Uint8ClampedArray(buf, 16), w, h), 0, 0);
    ctx.imageSmoothingEnabled = w !== canvas.width;
    ctx.drawImage(off, 0, 0, canvas.width, canvas.height);
    const now = performance.now();
    // From the first input of a change to the first frame of the render it started.
    if (generation !== state.generation && state.inputAt > 0) {
      state.latencies.push(now - state.inputAt);
      state.inputAt = 0;
    }
    state.frameLog.push([now, generation, w, h, spp]);
    if (state.frameLog.length > 5000) state.frameLog.shift();
    state.generation = generation; state.spp = spp; state.stage = st ? st.stage : "";
    state.frames += 1;
    canvas.dataset.frames = state.frames;
  }

  let syncing = false;
  function syncControls(msg) {
    syncing = true;
    const p = msg.camera.projection;
    const persp = p.kind === "perspective";
    $("fov").disabled = $("aperture").disabled = $("focus").disabled = !persp;
    if (persp && document.activeElement !== $("fov")) $("fov").value = p.fovy;
    if (persp && document.activeElement !== $("aperture")) $("aperture").value = p.aperture;
    if (persp && document.activeElement !== $("focus")) $("focus").value = p.focus;
    if (document.activeElement !== $("exposure")) $("exposure").value = msg.exposure;
    if (document.activeElement !== $("gamma")) $("gamma").value = msg.gamma;
    const integrator = $("integrator");
    if (integrator.options.length !== msg.integrators.length) {
      integrator.replaceChildren(...msg.integrators.map((name) => new Option(name, name)));
    }
    if (document.activeElement !== integrator) integrator.value = msg.integrator;
    if (document.activeElement !== $("spp")) $("spp").value = msg.target_spp;
    if (document.activeElement !== $("channel")) $("channel").value = msg.channel;
    // Without Open Image Denoise the toggle is off and disabled, with the reason beside it.
    $("denoise").checked = msg.denoise;
    $("denoise").disabled = msg.denoise_unavailable !== null;
    $("denoise-note").textContent = msg.denoise_unavailable ? "denoise unavailable: " + msg.denoise_unavailable : "";
    $("watch-note").textContent = msg.unwatched !== null ? msg.unwatched : `watching ${msg.watched} files`;
    syncing = false;
  }

  // Vector helpers on [x, y, z].
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const mul = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const len = (a) => Math.sqrt(dot(a, a));
  const norm = (a) => mul(a, 1 / (len(a) || 1));
  // Rodrigues' rotation of v about the unit axis k by angle t.
  const rotate = (v, k, t) => {
    const c = Math.cos(t), s = Math.sin(t);
    return add(add(mul(v, c), mul(cross(k, v), s)), mul(k, dot(k, v) * (1 - c)));
  };

  function change(f) {
    if (!camera) return;
    if (!state.inputAt) state.inputAt = performance.now();
    const c = JSON.parse(JSON.stringify(pending || camera));
    f(c);
    pending = c;
    camera = c;
  }

  function frameLoop() {
    if (pending) {
      send({ type: "camera", camera: pending });
      pending = null;
    }
    requestAnimationFrame(frameLoop);
  }

  function orbit(c, dx, dy) {
    const up = norm(c.up);
    let off = sub(c.from, c.at);
    off = rotate(off, up, -dx * 0.008);
    const right = norm(cross(up, off));
    const next = rotate(off, right, -dy * 0.008);
    // Not over the pole: the up vector would become parallel to the view.
    if (Math.abs(dot(norm(next), up)) < 0.995) off = next;
    c.from = add(c.at, off);
  }

  function pan(c, dx, dy) {
    const view = sub(c.at, c.from);
    const right = norm(cross(view, c.up));
    const up = norm(cross(right, view));
    const p = c.projection;
    const scale = p.kind === "perspective"
      ? 2 * len(view) * Math.tan(p.fovy * Math.PI / 360) / canvas.clientHeight
      : p.height / canvas.clientHeight;
    const d = add(mul(right, -dx * scale), mul(up, dy * scale));
    c.from = add(c.from, d); c.at = add(c.at, d);
  }

  function dolly(c, amount) {
    const view = sub(c.at, c.from);
    const factor = Math.exp(amount);
    if (c.projection.kind === "orthographic") { c.projection.height *= factor; return; }
    c.from = sub(c.at, mul(view, factor));
  }

  function zoom(c, amount) {
    const p = c.projection;
    if (p.kind === "perspective") p.fovy = Math.min(170, Math.max(1, p.fovy * Math.exp(amount)));
    else p.height *= Math.exp(amount);
  }

  function move(c, forward, sideways, upwards) {
    const view = sub(c.at, c.from);
    const step = Math.max(len(view) * 0.05, 1e-3);
    const f = norm(view), r = norm(cross(view, c.up)), u = norm(c.up);
    const d = add(add(mul(f, forward * step), mul(r, sideways * step)), mul(u, upwards * step));
    c.from = add(c.from, d); c.at = add(c.at, d);
  }

  let dragging = null;
  canvas.addEventListener("contextmenu", (e) => e.preventDefault());
  canvas.addEventListener("pointerdown", (e) => {
    canvas.setPointerCapture(e.pointerId);
    dragging = { x: e.clientX, y: e.clientY, moved: 0, pan: e.button === 2 || e.shiftKey || e.button === 1 };
    canvas.style.cursor = "grabbing";
  });
  canvas.addEventListener("pointermove", (e) => {
    if (!dragging) return;
    const dx = e.clientX - dragging.x, dy = e.clientY - dragging.y;
    dragging.x = e.clientX; dragging.y = e.clientY;
    dragging.moved += Math.abs(dx) + Math.abs(dy);
    if (dx === 0 && dy === 0) return;
    change((c) => (dragging.pan ? pan(c, dx, dy) : orbit(c, dx, dy)));
  });
  canvas.addEventListener("pointerup", (e) => {
    const d = dragging;
    dragging = null;
    canvas.style.cursor = "grab";
    if (d && d.moved < 3 && !d.pan && camera && camera.projection.kind === "perspective") {
      const r = canvas.getBoundingClientRect();
      state.inputAt = performance.now();
      send({ type: "focus", x: (e.clientX - r.left) / r.width, y: (e.clientY - r.top) / r.height });
    }
  });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    const amount = Math.max(-1, Math.min(1, e.deltaY * 0.002));
    change((c) => (e.ctrlKey ? zoom(c, amount) : dolly(c, amount)));
  }, { passive: false });
  window.addEventListener("keydown", (e) => {
    if (e.target instanceof HTMLInputElement || e.target instanceof HTMLTextAreaElement) return;
    const k = e.key.toLowerCase();
    const moves = {
      arrowup: [1, 0, 0], w: [1, 0, 0], arrowdown: [-1, 0, 0], s: [-1, 0, 0],
      arrowleft: [0, -1, 0], a: [0, -1, 0], arrowright: [0, 1, 0], d: [0, 1, 0],
      q: [0, 0, -1], e: [0, 0, 1],
    };
    if (moves[k]) { change((c) => move(c, ...moves[k])); e.preventDefault(); }
    else if (k === "+" || k === "=") change((c) => zoom(c, -0.1));
    else if (k === "-") change((c) => zoom(c, 0.1));
    else if (k === "r") reset();
  });

  function reset() { pending = null; state.inputAt = performance.now(); send({ type: "reset" }); }
  const slider = (id, f) => $(id).addEventListener("input", () => {
    if (syncing) return;
    const v = parseFloat($(id).value);
    change((c) => { if (c.projection.kind === "perspective") f(c.projection, v); });
  });
  slider("fov", (p, v) => { p.fovy = v; });
  slider("aperture", (p, v) => { p.aperture = v; });
  slider("focus", (p, v) => { p.focus = v; });
  const display = () => send({
    type: "display", exposure: parseFloat($("exposure").value), gamma: parseFloat($("gamma").value),
  });
  $("exposure").addEventListener("input", display);
  $("gamma").addEventListener("input", display);
  $("reset").addEventListener("click", reset);
  $("print").addEventListener("click", () => {
    const t = $("camera-text");
    t.style.display = "block"; t.select();
    console.log(t.value);
  });
  $("pause").addEventListener("click", () => {
    send({ type: "pause", paused: !(state.status && state.status.stage === "paused") });
  });
  // The render's controls: the server checks every value and restarts the accumulation.
  $("integrator").addEventListener("change", () => send({ type: "integrator", name: $("integrator").value }));
  $("spp").addEventListener("change", () => {
    const spp = parseInt($("spp").value, 10);
    if (Number.isInteger(spp)) send({ type: "spp", spp });
  });
  $("channel").addEventListener("change", () => send({ type: "channel", channel: $("channel").value }));
  $("denoise").addEventListener("change", () => send({ type: "denoise", on: $("denoise").checked }));
  $("save-png").addEventListener("click", () => send({ type: "save", format: "png" }));
  $("save-exr").addEventListener("click", () => send({ type: "save", format: "exr" }));

  connect();
  requestAnimationFrame(frameLoop);
})();
