// One study: live progress while its units are computed, then its figures (Plotly JSON built
// server-side by simcore's study figures, drawn here in the page's theme).
import {
  LIVE,
  PLOT_CONFIG,
  api,
  decisionBadge,
  element,
  failureText,
  formatInteger,
  initApiKey,
  plotTheme,
  poll,
  studyPath,
  themedLayout,
} from "./common.js";

initApiKey();

const POLL_MS = 1000;

const root = document.getElementById("study");
const id = root.dataset.studyId;
const path = studyPath(id);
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

let doing = "load the study";
let follower = null;

cancel.addEventListener("click", async () => {
  cancel.disabled = true;
  try {
    await api(path, { method: "DELETE" });
    follower?.wake();
  } catch (error) {
    statusLine.textContent = failureText("cancel the study", error, null);
  }
  cancel.disabled = false;
});

/** A figure of the server: its title as the caption (it wraps on a narrow screen), then the plot. */
function figureNode(figureId, figure) {
  const caption = figure.layout.title?.text || "";
  const plot = element("div", { class: "plot", id: `figure-${figureId}`, role: "img", "aria-label": caption });
  return element("figure", { class: "plot-figure" }, caption ? element("figcaption", { text: caption }) : null, plot);
}

async function draw() {
  const { data } = await api(`${path}/figures`);
  const theme = plotTheme();
  const nodes = data.figures.map(({ id: figureId, figure }) => figureNode(figureId, figure));
  figures.replaceChildren(...nodes);
  figuresBlock.hidden = false;
  await Promise.all(
    data.figures.map(({ figure }, index) =>
      window.Plotly.newPlot(nodes[index].lastChild, figure.data, themedLayout(figure.layout, theme), PLOT_CONFIG),
    ),
  );
  root.dataset.drawn = "true";
}

function show(study) {
  if (study.label) title.textContent = study.label;
  badge.textContent = study.status;
  badge.className = `badge status-${study.status}`;
  const { units_done: done, units_total: total } = study.progress;
  bar.max = total;
  bar.value = done;
  progressText.textContent = `${formatInteger(done)} of ${formatInteger(total)} work units done`;
  progressBlock.hidden = !LIVE.has(study.status);
  if (requestBlock.hidden) {
    document.getElementById("study-request").textContent = JSON.stringify(study.request, null, 2);
    requestBlock.hidden = false;
  }
  if (study.status === "failed") statusLine.textContent = `The study failed: ${study.error}`;
  else if (study.status === "cancelled") statusLine.textContent = "The study was cancelled.";
  else if (LIVE.has(study.status)) statusLine.textContent = `The study is ${study.status}.`;
  else statusLine.textContent = "The study is done.";
  showAnswer(study);
}

/** The study's answer in one sentence (launch windows, inverse designs) and its go/no-go, above the figures. */
function showAnswer(study) {
  const answer = document.getElementById("study-answer");
  answer.textContent = study.answer || "";
  answer.hidden = !study.answer;
  const badge = decisionBadge(study.decision, study.decision_reason);
  document.getElementById("study-decision").replaceChildren(...(badge ? [badge] : []));
  const reason = document.getElementById("decision-reason");
  reason.textContent = study.decision_reason || "";
  reason.hidden = !study.decision_reason;
}

async function step() {
  doing = "load the study";
  const { data: study } = await api(path);
  show(study);
  if (LIVE.has(study.status)) return POLL_MS;
  if (study.status === "succeeded") {
    doing = "draw the figures";
    await draw();
  }
  return null;
}

function follow() {
  follower = poll(step, {
    onError: (error, retryMs) => {
      if (error.status === 404) {
        badge.textContent = "not found";
        statusLine.textContent = "No such study.";
      } else {
        statusLine.textContent = failureText(doing, error, retryMs);
      }
    },
  });
}

// plotly.min.js is deferred: wait for it before the first draw.
if (document.readyState === "complete") follow();
else window.addEventListener("load", follow);
