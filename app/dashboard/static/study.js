// One study: live progress while its units are computed, then its figures (Plotly JSON built
// server-side by the study report's figure builders).
import { LIVE, PLOT_CONFIG, api, element, formatInteger, initApiKey } from "./common.js";

initApiKey();

const POLL_MS = 1000;

const root = document.getElementById("study");
const id = root.dataset.studyId;
const path = `/api/v1/studies/${encodeURIComponent(id)}`;
const statusLine = document.getElementById("study-status");
const badge = document.getElementById("study-status-badge");
const title = document.getElementById("study-title");
const progressBlock = document.getElementById("progress-block");
const bar = document.getElementById("study-progress");
const progressText = document.getElementById("progress-text");
const cancel = document.getElementById("study-cancel");
const figuresBlock = document.getElementById("figures-block");
const figures = document.getElementById("study-figures");
const requestBlock = document.getElementById("request-block");

let drawn = false;

cancel.addEventListener("click", async () => {
  cancel.disabled = true;
  try {
    await api(path, { method: "DELETE" });
  } catch (error) {
    statusLine.textContent = `Could not cancel the study: ${error.message}`;
  }
  refresh();
});

async function draw() {
  const { data } = await api(`${path}/figures`);
  const nodes = data.figures.map(({ id: figureId }) =>
    element("figure", { class: "plot-figure" }, element("div", { class: "plot", id: `figure-${figureId}` })),
  );
  figures.replaceChildren(...nodes);
  figuresBlock.hidden = false;
  data.figures.forEach(({ figure }, index) => {
    window.Plotly.newPlot(nodes[index].firstChild, figure.data, figure.layout, PLOT_CONFIG);
  });
  drawn = true;
  root.dataset.drawn = "true";
}

async function refresh() {
  let study;
  try {
    ({ data: study } = await api(path));
  } catch (error) {
    statusLine.textContent = error.status === 404 ? "No such study." : `Could not load the study: ${error.message}`;
    if (error.status !== 404) setTimeout(refresh, POLL_MS);
    return;
  }
  if (study.label) title.textContent = study.label;
  badge.textContent = study.status;
  badge.className = `badge status-${study.status}`;
  const { units_done: done, units_total: total } = study.progress;
  bar.max = total;
  bar.value = done;
  progressText.textContent = `${formatInteger(done)} of ${formatInteger(total)} work units done`;
  progressBlock.hidden = !LIVE.has(study.status);
  cancel.disabled = false;
  document.getElementById("study-request").textContent = JSON.stringify(study.request, null, 2);
  requestBlock.hidden = false;
  if (study.status === "failed") statusLine.textContent = `The study failed: ${study.error}`;
  else if (study.status === "cancelled") statusLine.textContent = "The study was cancelled.";
  else if (LIVE.has(study.status)) statusLine.textContent = `The study is ${study.status}.`;
  else statusLine.textContent = "The study is done.";
  if (LIVE.has(study.status)) {
    setTimeout(refresh, POLL_MS);
  } else if (study.status === "succeeded" && !drawn) {
    try {
      await draw();
    } catch (error) {
      statusLine.textContent = `Could not draw the figures: ${error.message}`;
    }
  }
}

// plotly.min.js is deferred: wait for it before the first draw.
if (document.readyState === "complete") refresh();
else window.addEventListener("load", refresh);
