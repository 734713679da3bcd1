#include "roi_page.h"

namespace kolsky::pipelines {

std::string roi_page_html() {
  return R"KOLSKY_PAGE(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>kolsky roi</title>
<style>
body{font-family:sans-serif;margin:0.5em}
#bar button{margin-right:0.3em}
#bar button.on{background:#246;color:#fff}
canvas{outline:1px solid #888;cursor:crosshair;max-width:100%}
#status{margin:0.4em 0;color:#333}
</style></head><body>
<div id="bar">
<button id="include-polygon" class="on">include polygon</button>
<button id="exclude-polygon">exclude polygon (hole)</button>
<button id="include-circle">include circle</button>
<button id="exclude-circle">exclude circle (hole)</button>
<button id="close">close polygon</button>
<button id="undo">undo</button>
<button id="save"><b>save mask</b></button>
</div>
<div id="status">Click vertices, then "close polygon" (or double-click). A circle: click its
centre, then a point on its edge. Shapes apply in order; green is inside.</div>
<canvas id="c"></canvas>
<script>
"use strict";
const img = new Image(), base = new Image();
const c = document.getElementById("c"), g = c.getContext("2d");
let tool = "include-polygon", shapes = [], open = [], hasBase = false;
function setTool(t){ tool = t; open = [];
  for (const b of document.querySelectorAll("#bar button")) b.classList.toggle("on", b.id === t);
  draw(); }
for (const t of ["include-polygon","exclude-polygon","include-circle","exclude-circle"])
  document.getElementById(t).onclick = () => setTool(t);
function imagePoint(ev){ const r = c.getBoundingClientRect();
  return [Math.floor((ev.clientX - r.left) * c.width / r.width),
          Math.floor((ev.clientY - r.top) * c.height / r.height)]; }
function closePolygon(){ if (open.length >= 3)
  shapes.push({mode: tool.split("-")[0], kind: "polygon", pts: open});
  open = []; draw(); }
c.addEventListener("click", ev => { const p = imagePoint(ev);
  if (tool.endsWith("circle")) {
    if (open.length === 0) { open = [p]; }
    else { const r = Math.round(Math.hypot(p[0]-open[0][0], p[1]-open[0][1]));
      if (r > 0) shapes.push({mode: tool.split("-")[0], kind: "circle", pts: [open[0]], r});
      open = []; }
  } else { open.push(p); }
  draw(); });
c.addEventListener("dblclick", closePolygon);
document.getElementById("close").onclick = closePolygon;
document.getElementById("undo").onclick = () => { if (open.length) open = []; else shapes.pop(); draw(); };
function path(s){ g.beginPath();
  if (s.kind === "circle") g.arc(s.pts[0][0], s.pts[0][1], s.r, 0, 2*Math.PI);
  else { g.moveTo(s.pts[0][0], s.pts[0][1]); for (const q of s.pts.slice(1)) g.lineTo(q[0], q[1]); g.closePath(); } }
function draw(){ g.globalCompositeOperation = "source-over"; g.drawImage(img, 0, 0);
  const m = document.createElement("canvas"); m.width = c.width; m.height = c.height;
  const mg = m.getContext("2d");
  if (hasBase) mg.drawImage(base, 0, 0);
  for (const s of shapes) { mg.globalCompositeOperation = s.mode === "include" ? "source-over" : "destination-out";
    mg.fillStyle = "#0f0"; mg.beginPath();
    if (s.kind === "circle") mg.arc(s.pts[0][0], s.pts[0][1], s.r, 0, 2*Math.PI);
    else { mg.moveTo(s.pts[0][0], s.pts[0][1]); for (const q of s.pts.slice(1)) mg.lineTo(q[0], q[1]); mg.closePath(); }
    mg.fill(); }
  g.globalAlpha = 0.35; g.drawImage(m, 0, 0); g.globalAlpha = 1;
  g.lineWidth = Math.max(1, c.width / 600);
  for (const s of shapes) { g.strokeStyle = s.mode === "include" ? "#0a0" : "#d00"; path(s); g.stroke(); }
  g.strokeStyle = "#fc0"; g.beginPath();
  open.forEach((q, i) => i ? g.lineTo(q[0], q[1]) : g.moveTo(q[0], q[1])); g.stroke();
  for (const q of open) g.fillRect(q[0]-2, q[1]-2, 5, 5); }
function shapesText(){ return shapes.map(s => s.mode + " " + s.kind + " " +
  (s.kind === "circle" ? [s.pts[0][0], s.pts[0][1], s.r].join(" ") : s.pts.flat().join(" "))).join("\n") + "\n"; }
const status = document.getElementById("status");
async function save(){ if (open.length >= 3 && tool.endsWith("polygon")) closePolygon();
  const r = await fetch("/save", {method: "POST", body: shapesText()});
  const t = await r.text(); status.textContent = t; document.title = r.ok ? "saved" : "error";
  if (r.ok) document.body.setAttribute("data-saved", "1"); }
document.getElementById("save").onclick = save;
function click(x, y){ const r = c.getBoundingClientRect();
  const o = {bubbles: true, clientX: r.left + (x + 0.5) * r.width / c.width,
             clientY: r.top + (y + 0.5) * r.height / c.height};
  c.dispatchEvent(new MouseEvent("click", o)); }
async function drive(steps){ for (const st of steps.split(";")) { const [k, v] = st.split(":");
  if (k === "tool") setTool(v); else if (k === "click") { const [x, y] = v.split(",").map(Number); click(x, y); }
  else if (k === "close") closePolygon(); else if (k === "save") await save(); } }
img.onload = async () => { c.width = img.naturalWidth; c.height = img.naturalHeight;
  const info = await (await fetch("/info")).json();
  if (info.base) { await new Promise(res => { base.onload = res; base.src = "/base.png"; }); hasBase = true; }
  status.textContent += " " + info.note; draw();
  const d = new URLSearchParams(location.search).get("drive"); if (d) drive(d); };
img.src = "/reference.png";
</script></body></html>
)KOLSKY_PAGE";
}

}  // namespace kolsky::pipelines
