// radiant preview: follows the server's status events, fetches a frame
// only when a newer one exists (one request at a time), draws the
// convergence plot and sends the controls.
"use strict";

const $ = (id) => document.getElementById(id);
const img = $("frame");
let status = null;
let shown = { frame: 0, layer: "final", exposure: "0" };
let loading = false;
let pixelBusy = false;
let pixelNext = null;
window.framesShown = 0;
// When each new frame appeared (ms), for the browser test's freshness check.
window.frameTimes = [];

function wanted() {
  return { frame: status ? status.frame : 0, layer: $("layer").value, exposure: $("exposure").value };
}

function loadFrame() {
  const w = wanted();
  if (loading || w.frame === 0) return;
  if (w.frame === shown.frame && w.layer === shown.layer && w.exposure === shown.exposure) return;
  loading = true;
  const next = new Image();
  next.onload = () => {
    img.src = next.src;
    if (w.frame !== shown.frame) {
      window.framesShown += 1;
      window.frameTimes.push(performance.now());
    }
    shown = w;
    img.dataset.frame = String(w.frame);
    loading = false;
    loadFrame();
  };
  next.onerror = () => { loading = false; };
  next.src = `/frame/${w.frame}.png?layer=${encodeURIComponent(w.layer)}&exposure=${w.exposure}`;
}

function fmt(x, digits) {
  return x === null || x === undefined ? "-" : Number(x).toFixed(digits);
}

function showProgress(s) {
  const lines = [`elapsed ${fmt(s.elapsed_s, 1)} s`];
  let fill = 0;
  if (s.pass === "heat" || (s.pass === "done" && s.sweeps > 0)) {
    lines.push(`sweeps ${s.sweeps}`, `residual ${s.residual.toExponential(3)} (tolerance ${s.tolerance.toExponential(1)})`,
      ...s.legend);
    fill = s.residual > 0 && s.tolerance > 0 && s.tolerance < 1
      ? Math.min(1, Math.max(0, Math.log10(s.residual) / Math.log10(s.tolerance))) : 1;
  } else if (s.pass === "radiosity" || (s.pass === "done" && s.spp === 0)) {
    lines.push(`shots ${s.shots}`, `unshot fraction ${s.unshot_fraction.toExponential(3)}`);
    fill = s.unshot_fraction > 0 ? Math.min(1, -Math.log10(s.unshot_fraction) / 4) : 1;
  } else {
    lines.push(`spp ${fmt(s.spp, 1)} (${s.min_spp}..${s.max_spp})`,
      `budget ${fmt(100 * s.fraction, 1)} %`,
      `converged pixels ${fmt(100 * s.converged_fraction, 1)} %`,
      `eta ${s.eta_s === null ? "-" : fmt(s.eta_s, 1) + " s"}`);
    fill = s.fraction;
  }
  lines.push(`frame ${s.frame} (${s.width} x ${s.height})`);
  $("progress").textContent = lines.join("\n");
  $("bar-fill").style.width = `${(100 * fill).toFixed(1)}%`;
}

function showLayers(names) {
  const select = $("layer");
  const have = Array.from(select.options).map((o) => o.value);
  if (names.length === 0 || have.join() === names.join()) return;
  const current = select.value;
  select.replaceChildren(...names.map((n) => new Option(n, n)));
  select.value = names.includes(current) ? current : names[0];
}

// The plot: log10 of the value against x, scaled to the points.
function drawPlot(s) {
  const canvas = $("plot");
  const g = canvas.getContext("2d");
  g.clearRect(0, 0, canvas.width, canvas.height);
  $("plot-label").textContent = s.plot ? `${s.plot} (log scale)` : "";
  const pts = s.history.filter((p) => p[1] > 0).map((p) => [p[0], Math.log10(p[1])]);
  if (pts.length < 2) return;
  const xs = pts.map((p) => p[0]);
  const ys = pts.map((p) => p[1]);
  const [x0, x1] = [Math.min(...xs), Math.max(...xs)];
  let [y0, y1] = [Math.min(...ys), Math.max(...ys)];
  if (y1 - y0 < 1e-9) { y0 -= 0.5; y1 += 0.5; }
  const m = 8;
  const px = (x) => m + ((x - x0) / Math.max(x1 - x0, 1e-12)) * (canvas.width - 2 * m);
  const py = (y) => canvas.height - m - ((y - y0) / (y1 - y0)) * (canvas.height - 2 * m);
  g.strokeStyle = "#6c9";
  g.beginPath();
  pts.forEach((p, k) => (k === 0 ? g.moveTo(px(p[0]), py(p[1])) : g.lineTo(px(p[0]), py(p[1]))));
  g.stroke();
  g.fillStyle = "#999";
  g.font = "11px monospace";
  g.fillText(`1e${y1.toFixed(1)}`, m, m + 10);
  g.fillText(`1e${y0.toFixed(1)}`, m, canvas.height - m - 2);
}

function onStatus(s) {
  status = s;
  const pass = $("pass");
  const stage = s.pass_name ? `${s.pass}: pass ${s.pass_number} ${s.pass_name}` : s.pass;
  pass.textContent = s.paused ? `${stage} (paused)` : stage;
  pass.dataset.pass = s.pass;
  $("pause").textContent = s.paused ? "Resume" : "Pause";
  $("interrupt").disabled = s.pass !== "radiosity";
  $("pause").disabled = $("stop").disabled = s.pass === "done";
  showProgress(s);
  showLayers(s.layers);
  drawPlot(s);
  loadFrame();
  if (s.pass === "done") {
    events.close();
    $("connection").textContent = "finished";
  }
}

function send(action) {
  fetch(`/control/${action}`, { method: "POST", headers: { "x-radiant-control": "1" } });
}

function readPixel(x, y) {
  if (pixelBusy) { pixelNext = [x, y]; return; }
  pixelBusy = true;
  fetch(`/pixel?x=${x}&y=${y}`)
    .then((r) => (r.ok ? r.json() : null))
    .then((v) => {
      if (v) {
        const values = status && status.legend.length > 0;
        const rows = Object.entries(v.layers).map(([name, c]) =>
          values ? `${name} ${c[0].toExponential(5)}` : `${name.padEnd(8)} ${c.map((x) => x.toExponential(4)).join("  ")}`);
        const what = values ? "values of the field drawn" : "W/(m² sr), RGB";
        $("readout").textContent = `pixel (${v.x}, ${v.y}), ${what}\n${rows.join("\n")}`;
      }
    })
    .finally(() => {
      pixelBusy = false;
      if (pixelNext) { const [a, b] = pixelNext; pixelNext = null; readPixel(a, b); }
    });
}

img.addEventListener("mousemove", (e) => {
  if (!status || status.width === 0) return;
  const x = Math.floor((e.offsetX / img.clientWidth) * status.width);
  const y = Math.floor((e.offsetY / img.clientHeight) * status.height);
  if (x >= 0 && y >= 0 && x < status.width && y < status.height) readPixel(x, y);
});

$("pause").addEventListener("click", () => send(status && status.paused ? "resume" : "pause"));
$("interrupt").addEventListener("click", () => send("interrupt"));
$("stop").addEventListener("click", () => send("stop"));
$("exposure").addEventListener("input", () => {
  $("exposure-value").textContent = `${$("exposure").value} EV`;
  loadFrame();
});
$("layer").addEventListener("change", loadFrame);

const events = new EventSource("/events");
events.addEventListener("status", (e) => onStatus(JSON.parse(e.data)));
events.onopen = () => { $("connection").textContent = "live"; };
events.onerror = () => {
  if (!status || status.pass !== "done") $("connection").textContent = "disconnected";
};
