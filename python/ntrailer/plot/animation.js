// The player of animation.html. Data: the JSON block #ntrailer-data written by animation.py
// (postures per frame, shape templates per segment in the segment's own frame, decimated plots).
// Static layers (grid, reference, full paths, plot curves) are drawn once per view change on
// offscreen canvases; a frame only blits them and draws the vehicle, the trail and the cursors.
(function () {
  "use strict";
  const D = JSON.parse(document.getElementById("ntrailer-data").textContent);
  const info = D.info;
  const N = info.trailers;
  const S = N + 1; // segments: 0 tractor .. N last trailer
  const T = D.t;
  const F = T.length;
  const T0 = T[0];
  const T1 = T[F - 1];
  const P = D.pose; // F x S x [theta, x, y]
  const C = D.colors;
  const $ = (id) => document.getElementById(id);

  // ---- time -----------------------------------------------------------------------------------
  function lowerIndex(ts, t) {
    // largest i with ts[i] <= t (0 if t < ts[0])
    let lo = 0;
    let hi = ts.length - 1;
    if (t <= ts[0]) return 0;
    if (t >= ts[hi]) return hi;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (ts[mid] <= t) lo = mid;
      else hi = mid;
    }
    return lo;
  }
  function sampleAt(ts, ys, t) {
    const i = lowerIndex(ts, t);
    if (i >= ts.length - 1) return ys[ts.length - 1];
    const a = (t - ts[i]) / (ts[i + 1] - ts[i] || 1);
    return ys[i] + a * (ys[i + 1] - ys[i]);
  }
  const poseBuf = new Float64Array(S * 3);
  function posesAt(t) {
    const i = lowerIndex(T, t);
    const j = Math.min(i + 1, F - 1);
    const a = j > i ? Math.max(0, Math.min(1, (t - T[i]) / (T[j] - T[i]))) : 0;
    const oi = i * S * 3;
    const oj = j * S * 3;
    for (let k = 0; k < S * 3; ++k) poseBuf[k] = P[oi + k] + a * (P[oj + k] - P[oi + k]);
    return poseBuf;
  }

  // ---- state ----------------------------------------------------------------------------------
  let cur = T0;
  let playing = false;
  let speed = 1;
  let lastTs = null;
  let scheduled = false;
  let renders = 0;
  const dpr = () => window.devicePixelRatio || 1;

  // ---- scene ----------------------------------------------------------------------------------
  const scene = $("scene");
  const sctx = scene.getContext("2d");
  const sceneStatic = document.createElement("canvas");
  let W = 1;
  let H = 1;
  const view = { cx: 0, cy: 0, scale: 100 };
  function fit() {
    const [x0, x1, y0, y1] = D.extent;
    const pad = 0.06 * Math.max(x1 - x0, y1 - y0, info.wheel_base);
    const w = x1 - x0 + 2 * pad;
    const h = y1 - y0 + 2 * pad;
    view.cx = (x0 + x1) / 2;
    view.cy = (y0 + y1) / 2;
    view.scale = Math.min(W / w, H / h);
    buildSceneStatic();
    requestRender();
  }
  const sx = (x) => W / 2 + (x - view.cx) * view.scale;
  const sy = (y) => H / 2 - (y - view.cy) * view.scale;

  function niceStep(pixels) {
    const raw = pixels / view.scale;
    const p = Math.pow(10, Math.floor(Math.log10(raw)));
    for (const m of [1, 2, 2.5, 5, 10]) if (m * p >= raw) return m * p;
    return 10 * p;
  }
  function fmtTick(v, step) {
    const d = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    return v.toFixed(Math.min(d + (step * Math.pow(10, d) % 1 ? 1 : 0), 4));
  }
  // the path of the first n points (all by default); stroked unless `open`
  function polyline(ctx, xs, ys, n, open) {
    ctx.beginPath();
    const m = n === undefined ? xs.length : n;
    for (let k = 0; k < m; ++k) {
      const X = sx(xs[k]);
      const Y = sy(ys[k]);
      if (k === 0) ctx.moveTo(X, Y);
      else ctx.lineTo(X, Y);
    }
    if (!open) ctx.stroke();
  }
  // the guidance point's path, from the frames
  const pathX = new Float64Array(F);
  const pathY = new Float64Array(F);
  for (let f = 0; f < F; ++f) {
    pathX[f] = P[(f * S + N) * 3 + 1];
    pathY[f] = P[(f * S + N) * 3 + 2];
  }

  function buildSceneStatic() {
    const r = dpr();
    sceneStatic.width = Math.max(1, Math.round(W * r));
    sceneStatic.height = Math.max(1, Math.round(H * r));
    const ctx = sceneStatic.getContext("2d");
    ctx.setTransform(r, 0, 0, r, 0, 0);
    ctx.fillStyle = "#fff";
    ctx.fillRect(0, 0, W, H);
    // metric grid
    const step = niceStep(90);
    const xa = view.cx - W / 2 / view.scale;
    const xb = view.cx + W / 2 / view.scale;
    const ya = view.cy - H / 2 / view.scale;
    const yb = view.cy + H / 2 / view.scale;
    ctx.lineWidth = 1;
    ctx.strokeStyle = "#ececec";
    ctx.fillStyle = "#888";
    ctx.font = "11px system-ui, sans-serif";
    for (let x = Math.ceil(xa / step) * step; x <= xb; x += step) {
      ctx.beginPath();
      ctx.moveTo(sx(x), 0);
      ctx.lineTo(sx(x), H);
      ctx.stroke();
      if (sx(x) < W - 60) ctx.fillText(fmtTick(x, step), sx(x) + 3, H - 5); // clear of "x [m]"
    }
    for (let y = Math.ceil(ya / step) * step; y <= yb; y += step) {
      ctx.beginPath();
      ctx.moveTo(0, sy(y));
      ctx.lineTo(W, sy(y));
      ctx.stroke();
      if (sy(y) > 30) ctx.fillText(fmtTick(y, step), 4, sy(y) - 3); // clear of "y [m]"
    }
    ctx.fillText("x [m]", W - 40, H - 5);
    ctx.fillText("y [m]", 4, 14);
    // scale bar
    ctx.strokeStyle = "#444";
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(60, H - 30);
    ctx.lineTo(60 + step * view.scale, H - 30);
    ctx.stroke();
    ctx.fillStyle = "#444";
    ctx.fillText(fmtTick(step, step) + " m", 60, H - 36);
    // reference
    const ref = D.reference;
    ctx.strokeStyle = C.reference;
    if (ref.kind === "path") {
      ctx.globalAlpha = 0.7;
      ctx.lineWidth = 3.5;
      ctx.setLineDash([9, 6]);
      polyline(ctx, ref.x, ref.y);
      ctx.setLineDash([]);
      ctx.globalAlpha = 1;
    } else {
      ctx.lineWidth = 4;
      ctx.beginPath();
      ctx.moveTo(sx(ref.bar[0]), sy(ref.bar[1]));
      ctx.lineTo(sx(ref.bar[2]), sy(ref.bar[3]));
      ctx.stroke();
      arrow(ctx, ref.arrow, C.reference);
    }
    // whole paths, faint
    ctx.lineWidth = 1;
    ctx.strokeStyle = C.tractor_path;
    ctx.setLineDash([2, 3]);
    polyline(ctx, D.tractor.x, D.tractor.y);
    ctx.setLineDash([6, 5]);
    ctx.strokeStyle = C.path;
    ctx.globalAlpha = 0.35;
    polyline(ctx, pathX, pathY);
    ctx.globalAlpha = 1;
    ctx.setLineDash([]);
    // tractor reversals: diamonds on the tractor's path
    ctx.strokeStyle = C.tractor_path;
    ctx.fillStyle = "#fff";
    ctx.lineWidth = 1.5;
    for (let k = 0; k < D.reversals.x.length; ++k) {
      const X = sx(D.reversals.x[k]);
      const Y = sy(D.reversals.y[k]);
      ctx.beginPath();
      ctx.moveTo(X, Y - 5);
      ctx.lineTo(X + 4, Y);
      ctx.lineTo(X, Y + 5);
      ctx.lineTo(X - 4, Y);
      ctx.closePath();
      ctx.fill();
      ctx.stroke();
    }
  }
  function arrow(ctx, a, color) {
    const x0 = sx(a[0]);
    const y0 = sy(a[1]);
    const x1 = sx(a[2]);
    const y1 = sy(a[3]);
    const ang = Math.atan2(y1 - y0, x1 - x0);
    const h = Math.max(7, 0.25 * Math.hypot(x1 - x0, y1 - y0));
    ctx.strokeStyle = color;
    ctx.fillStyle = color;
    ctx.lineWidth = 2.5;
    ctx.beginPath();
    ctx.moveTo(x0, y0);
    ctx.lineTo(x1 - 0.6 * h * Math.cos(ang), y1 - 0.6 * h * Math.sin(ang));
    ctx.stroke();
    ctx.beginPath();
    ctx.moveTo(x1, y1);
    ctx.lineTo(x1 - h * Math.cos(ang - 0.4), y1 - h * Math.sin(ang - 0.4));
    ctx.lineTo(x1 - h * Math.cos(ang + 0.4), y1 - h * Math.sin(ang + 0.4));
    ctx.closePath();
    ctx.fill();
  }

  const fold = info.folding_angle === null || info.folding_angle === undefined
    ? Infinity : info.folding_angle;
  function drawVehicle(ctx, poses, color, fillAlpha, foldMark) {
    for (let i = 0; i < S; ++i) {
      const th = poses[3 * i];
      const px = poses[3 * i + 1];
      const py = poses[3 * i + 2];
      const c = Math.cos(th);
      const s = Math.sin(th);
      const X = (p) => sx(px + c * p[0] - s * p[1]);
      const Y = (p) => sy(py + s * p[0] + c * p[1]);
      for (const sh of D.shapes[i]) {
        const pts = sh.points;
        if (sh.kind === "polygon") {
          ctx.beginPath();
          for (let k = 0; k < pts.length; ++k) {
            if (k === 0) ctx.moveTo(X(pts[k]), Y(pts[k]));
            else ctx.lineTo(X(pts[k]), Y(pts[k]));
          }
          ctx.closePath();
          if (sh.role === "body") {
            ctx.globalAlpha = fillAlpha;
            ctx.fillStyle = color;
            ctx.fill();
            ctx.globalAlpha = 1;
            ctx.strokeStyle = color;
            ctx.lineWidth = 1.3;
            ctx.stroke();
          } else {
            ctx.fillStyle = color;
            ctx.fill();
          }
        } else if (sh.kind === "line") {
          ctx.strokeStyle = color;
          ctx.lineWidth = 2.2;
          ctx.lineCap = "round";
          ctx.beginPath();
          ctx.moveTo(X(pts[0]), Y(pts[0]));
          ctx.lineTo(X(pts[1]), Y(pts[1]));
          ctx.stroke();
        } else if (sh.kind === "circle") {
          // a hitch is white; red and large enough to see at any zoom while its joint is folded
          // (|beta_i| > folding angle)
          const folded = sh.role === "hitch" && foldMark && i >= 1 &&
            Math.abs(poses[3 * (i - 1)] - poses[3 * i]) > fold;
          const rad = Math.max(folded ? 5 : 2, sh.radius * view.scale);
          ctx.beginPath();
          ctx.arc(X(pts[0]), Y(pts[0]), rad, 0, 2 * Math.PI);
          ctx.fillStyle = folded ? C.limit : sh.role === "hitch" ? "#fff" : color;
          ctx.fill();
          ctx.strokeStyle = folded ? C.limit : color;
          ctx.lineWidth = 1.3;
          ctx.stroke();
        }
      }
    }
  }
  const initialPoses = Float64Array.from(P.slice(0, S * 3));

  function drawScene() {
    const r = dpr();
    sctx.setTransform(1, 0, 0, 1, 0, 0);
    sctx.drawImage(sceneStatic, 0, 0);
    sctx.setTransform(r, 0, 0, r, 0, 0);
    if ($("ghost").checked) {
      sctx.globalAlpha = 0.55;
      drawVehicle(sctx, initialPoses, C.initial, 0.3);
      sctx.globalAlpha = 1;
    }
    const fi = lowerIndex(T, cur);
    if ($("trail").checked) {
      sctx.strokeStyle = C.path;
      sctx.lineWidth = 2;
      polyline(sctx, pathX, pathY, fi + 1, true);
      const tp = posesAt(cur);
      sctx.lineTo(sx(tp[3 * N + 1]), sy(tp[3 * N + 2]));
      sctx.stroke();
    }
    if (D.reference.kind === "path") {
      const x = sampleAt(T, D.reference.x, cur);
      const y = sampleAt(T, D.reference.y, cur);
      sctx.fillStyle = C.reference;
      sctx.beginPath();
      sctx.arc(sx(x), sy(y), 5, 0, 2 * Math.PI);
      sctx.fill();
    }
    drawVehicle(sctx, posesAt(cur), C.vehicle, 0.18, true);
  }

  // ---- readout --------------------------------------------------------------------------------
  const statusNames = ["ok", "goal reached", "invalid input", "numerical failure"];
  function readout() {
    const p = posesAt(cur);
    let worst = 0;
    let wi = 1;
    for (let i = 1; i <= N; ++i) {
      const b = Math.abs(p[3 * (i - 1)] - p[3 * i]);
      if (b > worst) {
        worst = b;
        wi = i;
      }
    }
    const e = D.plots[0].series.map((s) => sampleAt(s.t, s.y, cur));
    const w0 = sampleAt(D.plots[2].series[0].t, D.plots[2].series[0].y, cur);
    const v0 = sampleAt(D.plots[3].series[0].t, D.plots[3].series[0].y, cur);
    const st = D.status[lowerIndex(T, cur)];
    $("readout").textContent =
      `t        ${cur.toFixed(2)} s\n` +
      `e        [${e.map((v) => v.toFixed(3)).join(", ")}]\n` +
      `ω0, v0   ${w0.toFixed(3)} rad/s, ${v0.toFixed(3)} m/s` + (v0 < 0 ? " (reverse)" : "") + "\n" +
      `max|β|   ${worst.toFixed(3)} rad (joint ${wi})${worst > fold ? " FOLDED" : ""}\n` +
      `status   ${statusNames[st] || st}`;
  }

  // ---- plots ----------------------------------------------------------------------------------
  const plotBox = $("plots");
  const M = { l: 54, r: 8, t: 16, b: 18 };
  const plots = D.plots.map((pd) => {
    const cv = document.createElement("canvas");
    cv.setAttribute("aria-label", pd.title);
    plotBox.appendChild(cv);
    let lo = Infinity;
    let hi = -Infinity;
    for (const s of pd.series)
      for (const v of s.y)
        if (v !== null) {
          lo = Math.min(lo, v);
          hi = Math.max(hi, v);
        }
    for (const v of pd.limits) {
      lo = Math.min(lo, v);
      hi = Math.max(hi, v);
    }
    if (!(hi > lo)) {
      lo -= 1;
      hi += 1;
    }
    const pad = 0.08 * (hi - lo);
    return { pd, cv, ctx: cv.getContext("2d"), bg: document.createElement("canvas"),
             lo: lo - pad, hi: hi + pad, w: 1, h: 1 };
  });
  function plotX(p, t) {
    return M.l + ((t - T0) / (T1 - T0 || 1)) * (p.w - M.l - M.r);
  }
  function plotY(p, v) {
    return M.t + ((p.hi - v) / (p.hi - p.lo)) * (p.h - M.t - M.b);
  }
  function buildPlot(p) {
    const r = dpr();
    p.bg.width = Math.max(1, Math.round(p.w * r));
    p.bg.height = Math.max(1, Math.round(p.h * r));
    const ctx = p.bg.getContext("2d");
    ctx.setTransform(r, 0, 0, r, 0, 0);
    ctx.fillStyle = "#fff";
    ctx.fillRect(0, 0, p.w, p.h);
    ctx.font = "10px system-ui, sans-serif";
    // y grid
    const span = p.hi - p.lo;
    const raw = span / Math.max(2, Math.floor((p.h - M.t - M.b) / 22));
    const e = Math.pow(10, Math.floor(Math.log10(raw)));
    let step = e;
    for (const m of [1, 2, 2.5, 5, 10]) if (m * e >= raw) { step = m * e; break; }
    ctx.strokeStyle = "#eee";
    ctx.fillStyle = "#777";
    ctx.lineWidth = 1;
    for (let v = Math.ceil(p.lo / step) * step; v <= p.hi; v += step) {
      const y = plotY(p, v);
      ctx.beginPath();
      ctx.moveTo(M.l, y);
      ctx.lineTo(p.w - M.r, y);
      ctx.stroke();
      ctx.fillText(fmtNum(v, step), 4, y + 3);
    }
    // x grid
    const tstep = niceTime((T1 - T0) / Math.max(2, Math.floor((p.w - M.l - M.r) / 60)));
    for (let t = Math.ceil(T0 / tstep) * tstep; t <= T1 + 1e-9; t += tstep) {
      const x = plotX(p, t);
      ctx.beginPath();
      ctx.moveTo(x, M.t);
      ctx.lineTo(x, p.h - M.b);
      ctx.stroke();
      ctx.fillText(fmtNum(t, tstep), x - 6, p.h - 5);
    }
    ctx.strokeStyle = "#bbb";
    ctx.strokeRect(M.l, M.t, p.w - M.l - M.r, p.h - M.t - M.b);
    if (p.lo < 0 && p.hi > 0) {
      ctx.strokeStyle = "#aaa";
      ctx.beginPath();
      ctx.moveTo(M.l, plotY(p, 0));
      ctx.lineTo(p.w - M.r, plotY(p, 0));
      ctx.stroke();
    }
    ctx.strokeStyle = C.limit;
    ctx.setLineDash([5, 4]);
    for (const v of p.pd.limits) {
      ctx.beginPath();
      ctx.moveTo(M.l, plotY(p, v));
      ctx.lineTo(p.w - M.r, plotY(p, v));
      ctx.stroke();
    }
    ctx.setLineDash([]);
    ctx.save();
    ctx.beginPath();
    ctx.rect(M.l, M.t, p.w - M.l - M.r, p.h - M.t - M.b);
    ctx.clip();
    for (const s of p.pd.series) {
      ctx.strokeStyle = s.color;
      ctx.lineWidth = 1.4;
      ctx.setLineDash(s.dash ? [5, 4] : []);
      ctx.beginPath();
      let started = false;
      for (let k = 0; k < s.t.length; ++k) {
        if (s.y[k] === null) { started = false; continue; }
        const x = plotX(p, s.t[k]);
        const y = plotY(p, s.y[k]);
        if (!started) { ctx.moveTo(x, y); started = true; } else ctx.lineTo(x, y);
      }
      ctx.stroke();
    }
    ctx.restore();
    ctx.setLineDash([]);
    // title and legend
    ctx.font = "11px system-ui, sans-serif";
    ctx.fillStyle = "#222";
    ctx.fillText(`${p.pd.title} [${p.pd.unit}]`, M.l, 12);
    let x = p.w - M.r;
    const items = p.pd.series.length > 8
      ? [p.pd.series[0], p.pd.series[p.pd.series.length - 1]] : p.pd.series.slice();
    if (p.pd.limits.length) items.push({ label: "limit", color: C.limit });
    for (const s of items.reverse()) {
      const w = ctx.measureText(s.label).width;
      x -= w;
      ctx.fillStyle = s.color;
      ctx.fillText(s.label, x, 12);
      x -= 10;
    }
  }
  function fmtNum(v, step) {
    const d = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    return (Math.abs(v) < step / 1e6 ? 0 : v).toFixed(Math.min(d + 1, 4)).replace(/\.?0+$/, "") || "0";
  }
  function niceTime(raw) {
    const e = Math.pow(10, Math.floor(Math.log10(raw)));
    for (const m of [1, 2, 5, 10]) if (m * e >= raw) return m * e;
    return 10 * e;
  }
  function drawPlots() {
    const r = dpr();
    for (const p of plots) {
      const ctx = p.ctx;
      ctx.setTransform(1, 0, 0, 1, 0, 0);
      ctx.drawImage(p.bg, 0, 0);
      ctx.setTransform(r, 0, 0, r, 0, 0);
      const x = plotX(p, cur);
      ctx.strokeStyle = "#000";
      ctx.lineWidth = 1;
      ctx.beginPath();
      ctx.moveTo(x, M.t);
      ctx.lineTo(x, p.h - M.b);
      ctx.stroke();
      for (const s of p.pd.series) {
        const v = sampleAt(s.t, s.y, cur);
        if (v === null || !isFinite(v)) continue;
        ctx.fillStyle = s.color;
        ctx.beginPath();
        ctx.arc(x, plotY(p, v), 2.6, 0, 2 * Math.PI);
        ctx.fill();
      }
    }
  }

  // ---- sizes ----------------------------------------------------------------------------------
  function resize() {
    const r = dpr();
    const sb = scene.getBoundingClientRect();
    const nw = Math.max(50, sb.width);
    const nh = Math.max(50, sb.height);
    const refit = W <= 1;
    if (!refit) view.scale *= Math.min(nw / W, nh / H);
    W = nw;
    H = nh;
    scene.width = Math.round(W * r);
    scene.height = Math.round(H * r);
    for (const p of plots) {
      const b = p.cv.getBoundingClientRect();
      p.w = Math.max(50, b.width);
      p.h = Math.max(40, b.height);
      p.cv.width = Math.round(p.w * r);
      p.cv.height = Math.round(p.h * r);
      buildPlot(p);
    }
    if (refit) fit();
    else buildSceneStatic();
    render();
  }

  // ---- loop -----------------------------------------------------------------------------------
  function render() {
    scheduled = false;
    drawScene();
    drawPlots();
    readout();
    const fi = lowerIndex(T, cur);
    if (document.activeElement !== slider || !sliderHeld) slider.value = String(fi);
    $("time").textContent = `t = ${cur.toFixed(2)} s / ${T1.toFixed(2)} s`;
    renders += 1;
  }
  function requestRender() {
    if (!scheduled) {
      scheduled = true;
      requestAnimationFrame(tick);
    }
  }
  function tick(ts) {
    if (playing) {
      if (lastTs !== null) {
        const dt = Math.min(0.1, (ts - lastTs) / 1000); // a hidden tab does not jump ahead
        cur += dt * speed;
        if (cur >= T1) {
          if ($("loop").checked) cur = T0 + ((cur - T0) % (T1 - T0 || 1));
          else {
            cur = T1;
            setPlaying(false);
          }
        }
      }
      lastTs = ts;
    }
    render();
    if (playing) requestRender();
  }
  function setPlaying(on) {
    if (on && cur >= T1) cur = T0;
    playing = on;
    lastTs = null;
    $("play").innerHTML = on ? "&#10074;&#10074; pause" : "&#9654; play";
    if (on) requestRender();
  }
  function seek(t) {
    cur = Math.max(T0, Math.min(T1, t));
    requestRender();
  }

  // ---- controls -------------------------------------------------------------------------------
  const slider = $("slider");
  let sliderHeld = false;
  slider.max = String(F - 1);
  slider.addEventListener("input", () => seek(T[Number(slider.value)]));
  slider.addEventListener("pointerdown", () => { sliderHeld = true; });
  window.addEventListener("pointerup", () => { sliderHeld = false; });
  $("play").addEventListener("click", () => setPlaying(!playing));
  $("speed").addEventListener("change", (e) => { speed = Number(e.target.value); });
  for (const id of ["trail", "ghost"]) $(id).addEventListener("change", requestRender);
  $("fit").addEventListener("click", fit);
  window.addEventListener("keydown", (e) => {
    // form controls keep their own keys (space on a button clicks it, arrows move the slider)
    if (e.target instanceof HTMLSelectElement || e.target instanceof HTMLButtonElement ||
        e.target instanceof HTMLInputElement) return;
    const frameStep = (T1 - T0) / Math.max(1, F - 1);
    if (e.key === " ") { e.preventDefault(); setPlaying(!playing); }
    else if (e.key === "ArrowRight") { e.preventDefault(); seek(cur + (e.shiftKey ? 1 : frameStep)); }
    else if (e.key === "ArrowLeft") { e.preventDefault(); seek(cur - (e.shiftKey ? 1 : frameStep)); }
    else if (e.key === "Home") seek(T0);
    else if (e.key === "End") seek(T1);
    else if (e.key === "f") fit();
  });
  // pan and zoom in the scene
  let drag = null;
  scene.addEventListener("pointerdown", (e) => {
    drag = { x: e.clientX, y: e.clientY, cx: view.cx, cy: view.cy };
    scene.setPointerCapture(e.pointerId);
    scene.classList.add("dragging");
  });
  scene.addEventListener("pointermove", (e) => {
    if (!drag) return;
    view.cx = drag.cx - (e.clientX - drag.x) / view.scale;
    view.cy = drag.cy + (e.clientY - drag.y) / view.scale;
    buildSceneStatic();
    requestRender();
  });
  scene.addEventListener("pointerup", () => { drag = null; scene.classList.remove("dragging"); });
  scene.addEventListener("wheel", (e) => {
    e.preventDefault();
    const b = scene.getBoundingClientRect();
    const mx = e.clientX - b.left;
    const my = e.clientY - b.top;
    const wx = view.cx + (mx - W / 2) / view.scale;
    const wy = view.cy - (my - H / 2) / view.scale;
    view.scale *= Math.exp(-e.deltaY * 0.0015);
    view.cx = wx - (mx - W / 2) / view.scale;
    view.cy = wy + (my - H / 2) / view.scale;
    buildSceneStatic();
    requestRender();
  }, { passive: false });
  // clicking or dragging on a time plot seeks
  for (const p of plots) {
    const go = (e) => {
      const b = p.cv.getBoundingClientRect();
      const a = (e.clientX - b.left - M.l) / (p.w - M.l - M.r);
      seek(T0 + a * (T1 - T0));
    };
    p.cv.addEventListener("pointerdown", (e) => { p.cv.setPointerCapture(e.pointerId); go(e); });
    p.cv.addEventListener("pointermove", (e) => { if (e.buttons & 1) go(e); });
  }

  // ---- header and legend ----------------------------------------------------------------------
  $("title").textContent = `${info.name}: ${info.description}`;
  const facts = [
    info.task_label,
    `${N} trailer${N === 1 ? "" : "s"}`,
    `${info.duration.toFixed(1)} s`,
    info.converged ? `converged at ${Number(info.convergence_time).toFixed(2)} s` : "not converged",
    `${info.tractor_reversals} tractor reversal${info.tractor_reversals === 1 ? "" : "s"}`,
    info.folded ? "FOLDED" : "no folding",
    `${info.frames} of ${info.rows} instants shown`,
  ];
  $("summary").textContent = facts.join(" · ");
  const key = (color, label, dash) =>
    `<div><span class="key" style="border-top-color:${color};` +
    `${dash ? "border-top-style:dashed" : ""}"></span>${label}</div>`;
  $("legend").innerHTML =
    key(C.reference, D.reference.kind === "path" ? "reference path" : "reference posture", D.reference.kind === "path") +
    key(C.path, `guidance point (trailer ${N})`, false) +
    key(C.tractor_path, `tractor path (◇ ${D.reversals.x.length} reversals)`, true) +
    key(C.initial, "initial configuration q(0)", false);

  // ---- go -------------------------------------------------------------------------------------
  new ResizeObserver(() => resize()).observe(document.body);
  resize();

  // A small API for scripts and tests.
  window.ntrailerPlayer = {
    play: () => setPlaying(true),
    pause: () => setPlaying(false),
    seek,
    setSpeed: (s) => { speed = Number(s); $("speed").value = String(s); },
    get time() { return cur; },
    get playing() { return playing; },
    get speed() { return speed; },
    get renders() { return renders; },
    get frames() { return F; },
    info,
    // world point -> CSS pixel in the scene canvas (for tests that look at pixels)
    toScreen: (x, y) => [sx(x), sy(y)],
  };
})();
