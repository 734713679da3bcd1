// The interactive viewer of `kolsky report` (pipelines/src/report_interactive.cc writes its
// data). Hand-written, no library, no network. Reads:
//   #kv-data   JSON: fields (names of the embedded fields, in order), frames [{camera_frame,
//              time_us, sim_time_us}], quant [per frame: lo, step per field], points {col, row,
//              x_px, y_px}, grid {x0_px, y0_px, dx_px, dy_px}, camera, background, cracks, pulses.
//   #kv-fields base64 of frames x fields x points uint16 codes (little-endian): value = lo +
//              code * step, 65535 = no value.
// Opened with ?viewer=STEPS it performs STEPS itself after loading (used by the tests): steps
// separated by ';', each `only` (hide the rest of the page), `frame:K` (the slider to frame
// index K, as a user's drag), `quantity:u|v`, `hover:X,Y` (a mouse move over the DIC panel at
// image pixel X, Y), `click-plot:NAME,X` (a click on plot NAME = pulses|stress at abscissa X),
// `zoom:F` (zoom by F about the view's centre). Results are in the DOM: #kv-readout, #kv-label,
// #kv-check, the attributes data-frame, data-cracks-drawn, data-panel-rect of #kv, and one
// line per step in #kv-drive-log: "STEP => frame=K cracks=P,S,D readout=TEXT".
(function () {
  "use strict";
  const NO_VALUE = 65535;
  const PANEL_CSS_PX = 360;
  const BAR_CSS_PX = 58;

  function start() {
    const root = document.getElementById("kv");
    const check = document.createElement("p");
    check.id = "kv-check";
    check.textContent = "viewer check: pending";
    try {
      init(root, check);
    } catch (e) {
      root.appendChild(check);
      check.textContent = "viewer check: FAILED " + (e && e.message ? e.message : e);
      throw e;
    }
  }

  function el(tag, attrs, parent) {
    const e = document.createElement(tag);
    for (const k in attrs || {}) {
      if (k === "text") e.textContent = attrs[k];
      else e.setAttribute(k, attrs[k]);
    }
    if (parent) parent.appendChild(e);
    return e;
  }

  function decodeFields(text) {
    const bin = atob(text.replace(/\s+/g, ""));
    const n = bin.length >> 1;
    const codes = new Uint16Array(n);
    for (let i = 0; i < n; ++i) codes[i] = bin.charCodeAt(2 * i) | (bin.charCodeAt(2 * i + 1) << 8);
    return codes;
  }

  // Colour maps of pipelines/src/svg_plot.cc: viridis-like and blue-white-red, t in [0, 1].
  const VIRIDIS = [[0.267, 0.005, 0.329], [0.231, 0.322, 0.545], [0.128, 0.567, 0.551],
                   [0.369, 0.789, 0.383], [0.993, 0.906, 0.144]];
  function colour(t, diverging) {
    t = Math.min(1, Math.max(0, t));
    let r, g, b;
    if (diverging) {
      if (t < 0.5) { const s = t / 0.5; r = 0.23 + 0.77 * s; g = 0.30 + 0.70 * s; b = 0.75 + 0.25 * s; }
      else { const s = (t - 0.5) / 0.5; r = 1 - 0.30 * s; g = 1 - 0.85 * s; b = 1 - 0.85 * s; }
    } else {
      const s = t * 4, k = Math.min(3, Math.floor(s)), w = s - k;
      r = VIRIDIS[k][0] * (1 - w) + VIRIDIS[k + 1][0] * w;
      g = VIRIDIS[k][1] * (1 - w) + VIRIDIS[k + 1][1] * w;
      b = VIRIDIS[k][2] * (1 - w) + VIRIDIS[k + 1][2] * w;
    }
    return [Math.round(255 * r), Math.round(255 * g), Math.round(255 * b)];
  }

  function niceTicks(lo, hi, target) {
    if (!(hi > lo)) return [lo];
    const raw = (hi - lo) / target, mag = Math.pow(10, Math.floor(Math.log10(raw)));
    let step = mag;
    for (const m of [1, 2, 2.5, 5, 10]) { step = m * mag; if (step >= raw) break; }
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step)
      out.push(Math.abs(v) < 1e-9 * step ? 0 : v);
    return out;
  }
  function tickText(v, step) {
    const digits = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    return digits > 4 ? v.toExponential(1) : v.toFixed(digits);
  }
  // [min, max] of an array (no spread or apply: arrays may be longer than the argument limit).
  function extent(values) {
    let lo = Infinity, hi = -Infinity;
    for (const v of values) { if (v < lo) lo = v; if (v > hi) hi = v; }
    return [lo, hi];
  }
  function fixed(v, d) { return Number.isFinite(v) ? v.toFixed(d) : "-"; }

  function init(root, check) {
    const data = JSON.parse(document.getElementById("kv-data").textContent);
    const codes = decodeFields(document.getElementById("kv-fields").textContent);
    const nf = data.fields.length, np = data.points.col.length, nframes = data.frames.length;
    if (codes.length !== nframes * nf * np)
      throw new Error("fields hold " + codes.length + " codes, expected " + nframes * nf * np);
    const hasSim = data.fields.indexOf("u_sim") >= 0;
    const cam = data.camera;
    const grid = data.grid;
    const cols = np ? extent(data.points.col)[1] + 1 : 1;
    const rows = np ? extent(data.points.row)[1] + 1 : 1;
    const cell = new Int32Array(rows * cols).fill(-1);
    for (let p = 0; p < np; ++p) cell[data.points.row[p] * cols + data.points.col[p]] = p;

    // value(frame, field, point): the dequantised value, NaN where there is none.
    function value(f, field, p) {
      const c = codes[(f * nf + field) * np + p];
      const q = data.quant[f];
      return c === NO_VALUE || q[2 * field] === null ? NaN : q[2 * field] + c * q[2 * field + 1];
    }

    const state = { frame: 0, quantity: "u", limits: "all", cracks: true, camera: true,
                    hover: null, playing: null };

    // ---- DOM ----
    root.textContent = "";
    const controls = el("div", { class: "kv-controls" }, root);
    const play = el("button", { id: "kv-play", type: "button", text: "play" }, controls);
    const slider = el("input", { id: "kv-slider", type: "range", min: "0", max: String(nframes - 1),
                                 step: "1", value: "0", "aria-label": "frame" }, controls);
    const label = el("span", { id: "kv-label" }, controls);
    const controls2 = el("div", { class: "kv-controls" }, root);
    const quantity = el("select", { id: "kv-quantity", "aria-label": "quantity" }, controls2);
    el("option", { value: "u", text: "u (horizontal displacement)" }, quantity);
    el("option", { value: "v", text: "v (vertical displacement, image y down)" }, quantity);
    const limits = el("select", { id: "kv-limits", "aria-label": "colour limits" }, controls2);
    el("option", { value: "all", text: "colour limits over all frames" }, limits);
    el("option", { value: "frame", text: "colour limits of this frame" }, limits);
    function toggle(id, text) {
      const l = el("label", {}, controls2);
      const box = el("input", { id: id, type: "checkbox" }, l);
      box.checked = true;
      l.appendChild(document.createTextNode(" " + text));
      return box;
    }
    const crackBox = toggle("kv-cracks", "cracks");
    const cameraBox = toggle("kv-camera", "camera frame");
    const zoomIn = el("button", { id: "kv-zoom-in", type: "button", text: "zoom +" }, controls2);
    const zoomOut = el("button", { id: "kv-zoom-out", type: "button", text: "zoom -" }, controls2);
    const zoomReset = el("button", { id: "kv-zoom-reset", type: "button", text: "reset view" }, controls2);

    // Field panels: the view shows image pixels [x0, x0 + W / k] x [y0, y0 + H / k].
    const half = [Math.abs(grid.dx_px) / 2 || 0.5, Math.abs(grid.dy_px) / 2 || 0.5];
    const xs = extent(data.points.x_px), ys = extent(data.points.y_px);
    const box = np ? { x0: xs[0] - half[0], y0: ys[0] - half[1], x1: xs[1] + half[0], y1: ys[1] + half[1] }
                   : { x0: 0, y0: 0, x1: 1, y1: 1 };
    const margin = 0.04 * Math.max(box.x1 - box.x0, box.y1 - box.y0);
    box.x0 -= margin; box.y0 -= margin; box.x1 += margin; box.y1 += margin;
    const W = PANEL_CSS_PX;
    const H = Math.round(Math.min(1.4 * W, Math.max(0.5 * W, W * (box.y1 - box.y0) / (box.x1 - box.x0))));
    const view = { x0: 0, y0: 0, k: 1 };
    function fitView() {
      view.k = Math.min(W / (box.x1 - box.x0), H / (box.y1 - box.y0));
      view.x0 = (box.x0 + box.x1) / 2 - W / (2 * view.k);
      view.y0 = (box.y0 + box.y1) / 2 - H / (2 * view.k);
    }
    fitView();
    const dpr = window.devicePixelRatio || 1;
    const panelsRow = el("div", { class: "kv-panels" }, root);
    const titles = ["DIC (measured)", hasSim ? "simulation, same points and time" : "simulation: " + data.simulation_note,
                    "DIC minus simulation"];
    const panels = titles.map(function (title, i) {
      const fig = el("figure", { class: "kv-panel" }, panelsRow);
      const cap = el("figcaption", { text: title }, fig);
      const wrap = el("div", { class: "kv-wrap" }, fig);
      const canvas = el("canvas", { id: ["kv-measured", "kv-simulated", "kv-difference"][i],
                                    class: "kv-field", width: String(Math.round(W * dpr)),
                                    height: String(Math.round(H * dpr)) }, wrap);
      canvas.style.width = W + "px";
      canvas.style.height = H + "px";
      const bar = el("canvas", { class: "kv-bar", width: String(Math.round(BAR_CSS_PX * dpr)),
                                 height: String(Math.round(H * dpr)) }, wrap);
      bar.style.width = BAR_CSS_PX + "px";
      bar.style.height = H + "px";
      const off = document.createElement("canvas");
      off.width = cols;
      off.height = rows;
      return { canvas: canvas, bar: bar, off: off, caption: cap };
    });
    const readout = el("div", { id: "kv-readout", text: "Hover over a field to read its values." }, root);
    const plotsRow = el("div", { class: "kv-plots" }, root);
    root.appendChild(check);

    const background = new Image();
    let backgroundReady = false;

    // ---- colour limits ----
    const allLimits = {};
    function fieldIndex(name) { return data.fields.indexOf(name); }
    function rangeOf(fields, frames) {
      let lo = Infinity, hi = -Infinity;
      for (const f of frames) {
        for (const i of fields) {
          const q = data.quant[f];
          if (i < 0 || q[2 * i] === null) continue;
          lo = Math.min(lo, q[2 * i]);
          hi = Math.max(hi, q[2 * i] + 65534 * q[2 * i + 1]);
        }
      }
      return lo <= hi ? [lo, hi] : [0, 1];
    }
    function differenceBound(frames) {
      const m = fieldIndex(state.quantity + "_dic"), s = fieldIndex(state.quantity + "_sim");
      let bound = 0;
      if (s < 0) return 1;
      for (const f of frames) {
        for (let p = 0; p < np; ++p) {
          const d = Math.abs(value(f, m, p) - value(f, s, p));
          if (d > bound) bound = d;
        }
      }
      return bound > 0 ? bound : 1;
    }
    function currentLimits() {
      const key = state.quantity + (state.limits === "all" ? "" : ":" + state.frame);
      if (allLimits[key]) return allLimits[key];
      const frames = state.limits === "all" ? Array.from({ length: nframes }, (_, i) => i) : [state.frame];
      const r = rangeOf([fieldIndex(state.quantity + "_dic"), fieldIndex(state.quantity + "_sim")], frames);
      if (r[1] === r[0]) { r[0] -= 0.5; r[1] += 0.5; }
      const d = differenceBound(frames);
      const out = { field: r, difference: [-d, d] };
      if (state.limits === "all") allLimits[key] = out;
      return out;
    }

    // ---- drawing ----
    function panelValue(i, f, p) {
      const m = value(f, fieldIndex(state.quantity + "_dic"), p);
      if (i === 0) return m;
      const s = hasSim ? value(f, fieldIndex(state.quantity + "_sim"), p) : NaN;
      return i === 1 ? s : m - s;
    }
    function paintOffscreen(i, lim) {
      const ctx = panels[i].off.getContext("2d");
      const img = ctx.createImageData(cols, rows);
      const [lo, hi] = i === 2 ? lim.difference : lim.field;
      for (let p = 0; p < np; ++p) {
        const v = panelValue(i, state.frame, p);
        if (!Number.isFinite(v)) continue;
        const c = colour((v - lo) / (hi - lo), i === 2);
        const o = 4 * (data.points.row[p] * cols + data.points.col[p]);
        img.data[o] = c[0]; img.data[o + 1] = c[1]; img.data[o + 2] = c[2]; img.data[o + 3] = 255;
      }
      ctx.putImageData(img, 0, 0);
    }
    function drawBar(i, lim) {
      const bar = panels[i].bar, ctx = bar.getContext("2d");
      const [lo, hi] = i === 2 ? lim.difference : lim.field;
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      ctx.clearRect(0, 0, BAR_CSS_PX, H);
      const top = 10, height = H - 40;
      for (let y = 0; y < height; ++y) {
        const c = colour(1 - (y + 0.5) / height, i === 2);
        ctx.fillStyle = "rgb(" + c[0] + "," + c[1] + "," + c[2] + ")";
        ctx.fillRect(4, top + y, 14, 1);
      }
      ctx.fillStyle = "#222";
      ctx.font = "11px sans-serif";
      const ticks = niceTicks(lo, hi, 5);
      const step = ticks.length > 1 ? ticks[1] - ticks[0] : Math.abs(hi - lo) || 1;
      for (const v of ticks) ctx.fillText(tickText(v, step), 22, top + (hi - v) / (hi - lo) * height + 4);
      ctx.fillText((i === 2 ? "d" : "") + state.quantity + " (px)", 2, H - 12);
    }
    let cracksDrawn = "0,0,0";
    function drawCracks(ctx) {
      const fr = data.frames[state.frame];
      const w = 2 / view.k;
      let paths = 0, segments = 0, springs = 0;
      const cr = data.cracks;
      const sp = cr.springs;
      if (sp && data.times_known) {
        for (let i = 0; i < sp.x_px.length; ++i) {
          if (!(sp.time_us[i] <= fr.time_us)) continue;
          ctx.fillStyle = sp.tension[i] ? "#e0201b" : "#1f5fd6";
          ctx.fillRect(sp.x_px[i] - w, sp.y_px[i] - w, 2 * w, 2 * w);
          ++springs;
        }
      }
      const cc = cr.compared;
      if (cc) {
        ctx.strokeStyle = "#ff8c00";
        ctx.lineWidth = 1.5 * w;
        ctx.beginPath();
        for (let i = 0; i < cc.x0_px.length; ++i) {
          if (cc.first_frame[i] > fr.camera_frame) continue;
          ctx.moveTo(cc.x0_px[i], cc.y0_px[i]);
          ctx.lineTo(cc.x1_px[i], cc.y1_px[i]);
          ++segments;
        }
        ctx.stroke();
      }
      ctx.strokeStyle = "#00c8ff";
      ctx.lineWidth = w;
      for (const path of cr.dic) {
        if (path.frame !== fr.camera_frame || path.x_px.length === 0) continue;
        ctx.beginPath();
        ctx.moveTo(path.x_px[0], path.y_px[0]);
        for (let i = 1; i < path.x_px.length; ++i) ctx.lineTo(path.x_px[i], path.y_px[i]);
        ctx.stroke();
        ++paths;
      }
      cracksDrawn = paths + "," + segments + "," + springs;
    }
    function drawPanel(i) {
      const ctx = panels[i].canvas.getContext("2d");
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      ctx.fillStyle = "#777";
      ctx.fillRect(0, 0, W, H);
      ctx.setTransform(dpr * view.k, 0, 0, dpr * view.k, -dpr * view.k * view.x0, -dpr * view.k * view.y0);
      if (state.camera && backgroundReady) {
        ctx.imageSmoothingEnabled = true;
        ctx.globalAlpha = 0.6;
        ctx.drawImage(background, 0, 0);
        ctx.globalAlpha = 1;
      }
      ctx.imageSmoothingEnabled = false;
      if (i !== 0 && !hasSim) return;
      ctx.drawImage(panels[i].off, grid.x0_px - half[0], grid.y0_px - half[1],
                    cols * Math.abs(grid.dx_px || 1), rows * Math.abs(grid.dy_px || 1));
      if (state.cracks) drawCracks(ctx);
      if (state.hover !== null && state.hover.point >= 0) {
        const p = state.hover.point;
        ctx.strokeStyle = "#000";
        ctx.lineWidth = 1.5 / view.k;
        ctx.strokeRect(data.points.x_px[p] - half[0], data.points.y_px[p] - half[1], 2 * half[0], 2 * half[1]);
      }
    }
    function drawPanels() { for (let i = 0; i < 3; ++i) drawPanel(i); root.dataset.cracksDrawn = cracksDrawn; }
    function drawFrame() {
      const lim = currentLimits();
      for (let i = 0; i < 3; ++i) {
        if (i === 0 || hasSim) paintOffscreen(i, lim);
        drawBar(i, lim);
      }
      drawPanels();
      const fr = data.frames[state.frame];
      label.textContent = "frame " + (state.frame + 1) + " of " + nframes + " (camera frame " +
        fr.camera_frame + "), " + (data.times_known ? "t = " + fixed(fr.time_us, 2) + " us" : "no frame times") +
        (fr.sim_time_us !== null ? "; simulation at t = " + fixed(fr.sim_time_us, 2) + " us" : "");
      root.dataset.frame = String(state.frame);
      updateReadout();
      drawPlots();
    }

    // ---- hover readout ----
    // CSS pixels of a mouse event inside a canvas's content box, and back.
    function canvasPoint(canvas, ev, width, height) {
      const r = canvas.getBoundingClientRect();
      return [(ev.clientX - r.left - canvas.clientLeft) * width / canvas.clientWidth,
              (ev.clientY - r.top - canvas.clientTop) * height / canvas.clientHeight];
    }
    function clientPoint(canvas, cx, cy, width, height) {
      const r = canvas.getBoundingClientRect();
      return [r.left + canvas.clientLeft + cx * canvas.clientWidth / width,
              r.top + canvas.clientTop + cy * canvas.clientHeight / height];
    }
    function imagePoint(canvas, ev) {
      const [cx, cy] = canvasPoint(canvas, ev, W, H);
      return [view.x0 + cx / view.k, view.y0 + cy / view.k];
    }
    function pointAt(x, y) {
      if (!(grid.dx_px && grid.dy_px)) return -1;
      const c = Math.round((x - grid.x0_px) / grid.dx_px), r = Math.round((y - grid.y0_px) / grid.dy_px);
      if (c < 0 || r < 0 || c >= cols || r >= rows) return -1;
      return cell[r * cols + c];
    }
    function positionText(x, y) {
      let text = "x = " + fixed(x, 1) + " px, y = " + fixed(y, 1) + " px";
      if (cam) {
        text += " (x = " + fixed((x - cam.centre_px[0]) * cam.pixel_size_mm, 2) + " mm, y = " +
          fixed((cam.centre_px[1] - y) * cam.pixel_size_mm, 2) + " mm)";
      }
      return text;
    }
    function updateReadout() {
      const h = state.hover;
      if (h === null) return;
      const q = state.quantity;
      if (h.point < 0) {
        readout.textContent = positionText(h.x, h.y) + ": no DIC point here";
        return;
      }
      const p = h.point;
      const mm = function (v) { return cam && Number.isFinite(v) ? " (" + fixed(v * cam.pixel_size_mm, 4) + " mm)" : ""; };
      const m = panelValue(0, state.frame, p), s = panelValue(1, state.frame, p);
      let text = "point " + positionText(data.points.x_px[p], data.points.y_px[p]) + ", frame " +
        (state.frame + 1) + ": DIC " + q + " = " + (Number.isFinite(m) ? fixed(m, 3) + " px" + mm(m) : "not valid");
      if (hasSim) {
        text += "; simulation " + q + " = " + (Number.isFinite(s) ? fixed(s, 3) + " px" + mm(s) : "outside the blocks") +
          "; difference " + (Number.isFinite(m - s) ? fixed(m - s, 3) + " px" : "-");
      }
      readout.textContent = text;
    }
    panels.forEach(function (panel) {
      const c = panel.canvas;
      let drag = null;
      c.addEventListener("mousedown", function (ev) { drag = [ev.clientX, ev.clientY]; ev.preventDefault(); });
      window.addEventListener("mouseup", function () { drag = null; });
      c.addEventListener("mousemove", function (ev) {
        if (drag !== null && ev.buttons) {
          view.x0 -= (ev.clientX - drag[0]) * W / c.clientWidth / view.k;
          view.y0 -= (ev.clientY - drag[1]) * H / c.clientHeight / view.k;
          drag = [ev.clientX, ev.clientY];
        }
        const [x, y] = imagePoint(c, ev);
        state.hover = { x: x, y: y, point: pointAt(x, y) };
        updateReadout();
        drawPanels();
      });
      c.addEventListener("wheel", function (ev) {
        ev.preventDefault();
        const [cx, cy] = canvasPoint(c, ev, W, H);
        zoomAbout(ev.deltaY < 0 ? 1.25 : 0.8, cx, cy);
      }, { passive: false });
    });
    function zoomAbout(factor, cx, cy) {
      const ix = view.x0 + cx / view.k, iy = view.y0 + cy / view.k;
      view.k *= factor;
      view.x0 = ix - cx / view.k;
      view.y0 = iy - cy / view.k;
      drawPanels();
    }
    zoomIn.onclick = function () { zoomAbout(1.25, W / 2, H / 2); };
    zoomOut.onclick = function () { zoomAbout(0.8, W / 2, H / 2); };
    zoomReset.onclick = function () { fitView(); drawPanels(); };

    // ---- plots linked to the frame's time ----
    const pulses = data.pulses;
    const plots = [];
    function series(who, dashed) {
      const c = pulses[who];
      if (!c) return [];
      return [{ x: c.time_us, y: c.eps_i, colour: "#1f77b4", dashed: dashed, name: who + " incident" },
              { x: c.time_us, y: c.eps_r, colour: "#d62728", dashed: dashed, name: who + " reflected" },
              { x: c.time_us, y: c.eps_t, colour: "#2ca02c", dashed: dashed, name: who + " transmitted" }];
    }
    function stressSeries(xKey) {
      const out = [];
      if (pulses.measured) out.push({ x: pulses.measured[xKey], y: pulses.measured.stress_MPa, colour: "#1f77b4", dashed: false, name: "measured", curve: pulses.measured });
      if (pulses.simulated) out.push({ x: pulses.simulated[xKey], y: pulses.simulated.stress_MPa, colour: "#ff7f0e", dashed: true, name: "simulated", curve: pulses.simulated });
      return out;
    }
    if (pulses.measured || pulses.simulated) {
      plots.push({ name: "pulses", title: "Pulses at the specimen faces", xlabel: "time (us)", ylabel: "bar strain (1)",
                   series: series("measured", false).concat(series("simulated", true)), time: true });
      plots.push({ name: "stress", title: "Specimen stress (3-wave)", xlabel: "time (us)", ylabel: "stress (MPa)",
                   series: stressSeries("time_us"), time: true });
      plots.push({ name: "stress-strain", title: "Stress-strain, marker at the frame's time", xlabel: "strain (1)",
                   ylabel: "stress (MPa)", series: stressSeries("strain"), time: false });
    } else {
      el("p", { text: "No pulses in this case file (/experiment/pulses, /simulation/gauges): no plots to link." }, plotsRow);
    }
    const PW = 440, PH = 260, PL = 62, PR = 10, PT = 24, PB = 40;
    for (const plot of plots) {
      let lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
      for (const s of plot.series) {
        for (let i = 0; i < s.x.length; ++i) {
          if (!Number.isFinite(s.x[i]) || !Number.isFinite(s.y[i])) continue;
          lo = [Math.min(lo[0], s.x[i]), Math.min(lo[1], s.y[i])];
          hi = [Math.max(hi[0], s.x[i]), Math.max(hi[1], s.y[i])];
        }
      }
      for (let a = 0; a < 2; ++a) {
        if (!(hi[a] > lo[a])) { lo[a] = (Number.isFinite(lo[a]) ? lo[a] : 0) - 1; hi[a] = lo[a] + 2; }
        const pad = 0.04 * (hi[a] - lo[a]);
        lo[a] -= pad; hi[a] += pad;
      }
      plot.lo = lo; plot.hi = hi;
      plot.canvas = el("canvas", { id: "kv-plot-" + plot.name, class: "kv-plot", width: String(PW * dpr),
                                   height: String(PH * dpr) }, plotsRow);
      plot.canvas.style.width = PW + "px";
      plot.canvas.style.height = PH + "px";
      plot.toX = function (x) { return PL + (x - lo[0]) / (hi[0] - lo[0]) * (PW - PL - PR); };
      plot.toY = function (y) { return PT + (hi[1] - y) / (hi[1] - lo[1]) * (PH - PT - PB); };
      plot.fromX = function (px) { return lo[0] + (px - PL) / (PW - PL - PR) * (hi[0] - lo[0]); };
      plot.canvas.addEventListener("click", function (ev) {
        if (!data.times_known) return;
        const [px, py] = canvasPoint(plot.canvas, ev, PW, PH);
        let t = NaN;
        if (plot.time) {
          t = plot.fromX(px);
        } else {
          let best = Infinity;
          for (const s of plot.series) {
            for (let i = 0; i < s.x.length; ++i) {
              const d = Math.hypot(plot.toX(s.x[i]) - px, plot.toY(s.y[i]) - py);
              if (d < best) { best = d; t = s.curve.time_us[i]; }
            }
          }
        }
        if (Number.isFinite(t)) setFrame(nearestFrame(t));
      });
    }
    function interpolate(xs, ys, x) {
      for (let i = 1; i < xs.length; ++i) {
        if ((xs[i - 1] <= x && x <= xs[i]) && xs[i] > xs[i - 1])
          return ys[i - 1] + (ys[i] - ys[i - 1]) * (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
      }
      return NaN;
    }
    function drawPlots() {
      const t = data.frames[state.frame].time_us;
      for (const plot of plots) {
        const ctx = plot.canvas.getContext("2d");
        ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
        ctx.fillStyle = "#fff";
        ctx.fillRect(0, 0, PW, PH);
        ctx.strokeStyle = "#999";
        ctx.lineWidth = 1;
        ctx.strokeRect(PL, PT, PW - PL - PR, PH - PT - PB);
        ctx.fillStyle = "#222";
        ctx.font = "12px sans-serif";
        ctx.fillText(plot.title, PL, 15);
        ctx.font = "11px sans-serif";
        for (let a = 0; a < 2; ++a) {
          const ticks = niceTicks(plot.lo[a], plot.hi[a], 5);
          const step = ticks.length > 1 ? ticks[1] - ticks[0] : 1;
          for (const v of ticks) {
            const text = tickText(v, step);
            if (a === 0) ctx.fillText(text, plot.toX(v) - 3 * text.length, PH - PB + 14);
            else ctx.fillText(text, PL - 6 - 6 * text.length, plot.toY(v) + 4);
          }
        }
        ctx.fillText(plot.xlabel, PL + (PW - PL - PR) / 2 - 20, PH - 8);
        ctx.save();
        ctx.translate(11, PT + (PH - PT - PB) / 2 + 30);
        ctx.rotate(-Math.PI / 2);
        ctx.fillText(plot.ylabel, 0, 0);
        ctx.restore();
        ctx.save();
        ctx.beginPath();
        ctx.rect(PL, PT, PW - PL - PR, PH - PT - PB);
        ctx.clip();
        for (const s of plot.series) {
          ctx.strokeStyle = s.colour;
          ctx.lineWidth = 1.3;
          ctx.setLineDash(s.dashed ? [5, 3] : []);
          ctx.beginPath();
          let pen = false;
          for (let i = 0; i < s.x.length; ++i) {
            if (!Number.isFinite(s.x[i]) || !Number.isFinite(s.y[i])) { pen = false; continue; }
            if (pen) ctx.lineTo(plot.toX(s.x[i]), plot.toY(s.y[i]));
            else ctx.moveTo(plot.toX(s.x[i]), plot.toY(s.y[i]));
            pen = true;
          }
          ctx.stroke();
        }
        ctx.setLineDash([]);
        if (data.times_known && Number.isFinite(t)) {
          if (plot.time) {
            ctx.strokeStyle = "#000";
            ctx.lineWidth = 1;
            ctx.beginPath();
            ctx.moveTo(plot.toX(t), PT);
            ctx.lineTo(plot.toX(t), PH - PB);
            ctx.stroke();
            plot.canvas.dataset.cursorUs = String(t);
          } else {
            for (const s of plot.series) {
              const x = interpolate(s.curve.time_us, s.curve.strain, t), y = interpolate(s.curve.time_us, s.curve.stress_MPa, t);
              if (!Number.isFinite(x) || !Number.isFinite(y)) continue;
              ctx.fillStyle = s.colour;
              ctx.beginPath();
              ctx.arc(plot.toX(x), plot.toY(y), 4, 0, 2 * Math.PI);
              ctx.fill();
            }
          }
        }
        ctx.restore();
      }
    }
    function nearestFrame(t) {
      let best = 0, gap = Infinity;
      for (let f = 0; f < nframes; ++f) {
        const g = Math.abs(data.frames[f].time_us - t);
        if (g < gap) { gap = g; best = f; }
      }
      return best;
    }

    // ---- controls ----
    function setFrame(f) {
      state.frame = Math.max(0, Math.min(nframes - 1, f));
      slider.value = String(state.frame);
      drawFrame();
    }
    slider.addEventListener("input", function () { setFrame(Number(slider.value)); });
    quantity.addEventListener("change", function () { state.quantity = quantity.value; drawFrame(); });
    limits.addEventListener("change", function () { state.limits = limits.value; drawFrame(); });
    crackBox.addEventListener("change", function () { state.cracks = crackBox.checked; drawPanels(); });
    cameraBox.addEventListener("change", function () { state.camera = cameraBox.checked; drawPanels(); });
    play.addEventListener("click", function () {
      if (state.playing !== null) {
        clearInterval(state.playing);
        state.playing = null;
        play.textContent = "play";
        return;
      }
      if (state.frame === nframes - 1) setFrame(0);
      play.textContent = "pause";
      state.playing = setInterval(function () {
        if (state.frame >= nframes - 1) { play.click(); return; }
        setFrame(state.frame + 1);
      }, 120);
    });

    function drive(steps) {
      const log = el("ol", { id: "kv-drive-log" }, root);
      log.style.display = "none";
      for (const step of steps.split(";")) {
        const [name, arg] = step.split(":");
        if (name === "only") {
          const keep = [document.getElementById("viewer"), root];
          for (const child of Array.from(document.body.children)) {
            if (keep.indexOf(child) < 0 && child.tagName !== "SCRIPT" && child.tagName !== "STYLE") child.style.display = "none";
          }
          window.scrollTo(0, 0);
        } else if (name === "frame") {
          slider.value = arg;
          slider.dispatchEvent(new Event("input", { bubbles: true }));
        } else if (name === "quantity") {
          quantity.value = arg;
          quantity.dispatchEvent(new Event("change", { bubbles: true }));
        } else if (name === "hover") {
          const [x, y] = arg.split(",").map(Number);
          const c = panels[0].canvas;
          const [cx, cy] = clientPoint(c, (x - view.x0) * view.k, (y - view.y0) * view.k, W, H);
          c.dispatchEvent(new MouseEvent("mousemove", { bubbles: true, clientX: cx, clientY: cy }));
        } else if (name === "click-plot") {
          const [which, x] = arg.split(",");
          const plot = plots.find(function (p) { return p.name === which; });
          if (!plot) throw new Error("no plot " + which);
          const [cx, cy] = clientPoint(plot.canvas, plot.toX(Number(x)), PH / 2, PW, PH);
          plot.canvas.dispatchEvent(new MouseEvent("click", { bubbles: true, clientX: cx, clientY: cy }));
        } else if (name === "zoom") {
          zoomAbout(Number(arg), W / 2, H / 2);
        } else if (name) {
          throw new Error("unknown viewer step '" + step + "'");
        }
        el("li", { text: step + " => frame=" + state.frame + " cracks=" + root.dataset.cracksDrawn +
                         " readout=" + readout.textContent }, log);
      }
      const r = panels[0].canvas.getBoundingClientRect();
      root.dataset.panelRect = [r.left, r.top, r.width, r.height].map(Math.round).join(",");
    }

    function ready() {
      drawFrame();
      const steps = new URLSearchParams(window.location.search).get("viewer");
      if (steps) drive(steps);
      // Resources the page fetched from anywhere but itself (data: URIs): none expected.
      const fetched = performance.getEntriesByType("resource").filter(function (e) {
        return e.name.indexOf("data:") !== 0; }).length;
      check.textContent = "viewer check: ok frames=" + nframes + " points=" + np + " stride=" + data.stride +
        " fields=" + nf + " plots=" + plots.length + " background=" + (backgroundReady ? 1 : 0) +
        " fetched=" + fetched;
    }
    if (data.background) {
      background.onload = function () { backgroundReady = true; ready(); };
      background.onerror = function () { ready(); };
      background.src = data.background.uri;
    } else {
      ready();
    }
  }

  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
  else start();
})();
