// The studies list (newest first, polled faster while anything is queued or running, older pages
// along the API's next_cursor) and the form that starts a study from the default case.
import {
  JobPages,
  LIVE,
  api,
  element,
  failureText,
  formatInteger,
  formatTimestamp,
  initApiKey,
  pageSize,
  poll,
  shortId,
  studyPath,
  syncRows,
} from "./common.js";

initApiKey();

const LIVE_POLL_MS = 1000;
const IDLE_POLL_MS = 5000;

const body = document.getElementById("studies-body");
const state = document.getElementById("studies-state");
const empty = document.getElementById("studies-empty");
const more = document.getElementById("studies-more");
const form = document.getElementById("study-form");
const formState = document.getElementById("study-form-state");
const kind = document.getElementById("study-kind");
const groupField = document.getElementById("study-group-field");
const defaults = JSON.parse(document.getElementById("study-defaults").textContent);

const list = new JobPages("/api/v1/studies", { pageSize: pageSize(50) });
const rows = new Map();

function buildRow(study) {
  const name = study.label || shortId(study.id);
  const cancel = element("button", { type: "button", class: "danger small", text: "Cancel" });
  cancel.setAttribute("aria-label", `Cancel study ${name}`);
  cancel.addEventListener("click", async () => {
    cancel.disabled = true;
    try {
      await api(studyPath(study.id), { method: "DELETE" });
      follower.wake();
    } catch (error) {
      state.textContent = failureText(`cancel study ${shortId(study.id)}`, error, null);
    }
    cancel.disabled = false;
  });
  const cells = {
    name: element("td", {}, element("a", { href: `/studies/${encodeURIComponent(study.id)}`, text: name })),
    created: element("td", {}, element("time", { datetime: study.created_at, text: formatTimestamp(study.created_at) })),
    status: element("td", {}, element("span", { class: "badge" })),
    progress: element("td", { class: "progress-cell" }, element("progress", { max: "1", value: "0" }), element("span")),
    actions: element("td", {}, cancel, element("span", { class: "error-text" })),
  };
  const row = element("tr", { "data-study-id": study.id }, ...Object.values(cells));
  return { row, cells, cancel };
}

function updateRow({ cells, cancel }, study) {
  const badge = cells.status.firstChild;
  badge.textContent = study.status;
  badge.className = `badge status-${study.status}`;
  const { units_done: done, units_total: total, fraction } = study.progress;
  const [bar, text] = cells.progress.children;
  bar.max = total;
  bar.value = done;
  bar.setAttribute("aria-label", `${Math.round(fraction * 100)} % of the work units done`);
  text.textContent = `${formatInteger(done)} / ${formatInteger(total)}`;
  cancel.hidden = !LIVE.has(study.status);
  cells.actions.lastChild.textContent = study.status === "failed" ? study.error || "" : "";
}

function render(items) {
  syncRows(body, rows, items, { build: buildRow, update: updateRow });
  empty.hidden = items.length > 0;
  more.hidden = !list.hasOlder;
  const running = items.filter((s) => LIVE.has(s.status)).length;
  state.textContent = running ? `${running} stud${running === 1 ? "y" : "ies"} queued or running.` : "";
  return running;
}

const follower = poll(async () => (render(await list.refresh()) ? LIVE_POLL_MS : IDLE_POLL_MS), {
  onError: (error, retryMs) => {
    state.textContent = failureText("load the studies", error, retryMs);
  },
});

more.addEventListener("click", async () => {
  more.disabled = true;
  try {
    render(await list.loadOlder());
  } catch (error) {
    state.textContent = failureText("load older studies", error, null);
  }
  more.disabled = false;
});

function showGroup() {
  groupField.hidden = kind.value !== "group";
}

kind.addEventListener("change", showGroup);

form.addEventListener("submit", async (event) => {
  event.preventDefault();
  const value = (name) => form.elements[name].value.trim();
  const options = {
    step_min: Number(value("step_min")),
    day_step: Number(value("day_step")),
    sigma_shifts: value("sigma_shifts")
      .split(",")
      .map((part) => part.trim())
      .filter(Boolean)
      .map(Number),
  };
  if (kind.value === "group") options.runs = Number(value("runs"));
  const study = { kind: kind.value, request: defaults, options };
  if (kind.value === "group") study.group = value("group");
  formState.textContent = "Submitting…";
  try {
    const { data } = await api("/api/v1/studies", { method: "POST", body: study });
    window.location.assign(data.links.page);
  } catch (error) {
    const detail = error.payload && Array.isArray(error.payload.detail) ? error.payload.detail : null;
    formState.textContent = detail
      ? detail.map((d) => `${d.loc.slice(1).join(".")}: ${d.msg}`).join("; ")
      : `Could not start the study: ${error.message}`;
  }
});

showGroup();
