// The studies list (newest first, polled while anything is queued or running) and the form
// that starts a study from the default case.
import { LIVE, api, element, formatInteger, formatTimestamp, initApiKey, shortId } from "./common.js";

initApiKey();

const LIVE_POLL_MS = 1000;
const IDLE_POLL_MS = 5000;

const body = document.getElementById("studies-body");
const state = document.getElementById("studies-state");
const empty = document.getElementById("studies-empty");
const form = document.getElementById("study-form");
const formState = document.getElementById("study-form-state");
const kind = document.getElementById("study-kind");
const groupField = document.getElementById("study-group-field");
const defaults = JSON.parse(document.getElementById("study-defaults").textContent);

let timer = null;

function studyPath(id) {
  return `/api/v1/studies/${encodeURIComponent(id)}`;
}

function row(study) {
  const name = study.label || shortId(study.id);
  const cancel = element("button", { type: "button", class: "danger small", text: "Cancel" });
  cancel.setAttribute("aria-label", `Cancel study ${name}`);
  cancel.hidden = !LIVE.has(study.status);
  cancel.addEventListener("click", async () => {
    cancel.disabled = true;
    try {
      await api(studyPath(study.id), { method: "DELETE" });
    } catch (error) {
      state.textContent = `Could not cancel study ${shortId(study.id)}: ${error.message}`;
    }
    refresh();
  });
  const { units_done: done, units_total: total, fraction } = study.progress;
  const bar = element("progress", { max: String(total), value: String(done) });
  bar.setAttribute("aria-label", `${Math.round(fraction * 100)} % of the work units done`);
  return element(
    "tr",
    { "data-study-id": study.id },
    element("td", {}, element("a", { href: `/studies/${encodeURIComponent(study.id)}`, text: name })),
    element("td", {}, element("time", { datetime: study.created_at, text: formatTimestamp(study.created_at) })),
    element("td", {}, element("span", { class: `badge status-${study.status}`, text: study.status })),
    element(
      "td",
      { class: "progress-cell" },
      bar,
      element("span", { text: `${formatInteger(done)} / ${formatInteger(total)}` }),
    ),
    element("td", {}, study.status === "failed" ? element("span", { text: study.error || "" }) : cancel),
  );
}

async function refresh() {
  clearTimeout(timer);
  let live = false;
  try {
    const { data } = await api("/api/v1/studies?limit=100");
    body.replaceChildren(...data.items.map(row));
    empty.hidden = data.items.length > 0;
    live = data.items.some((s) => LIVE.has(s.status));
    state.textContent = "";
  } catch (error) {
    state.textContent = `Could not load the studies: ${error.message}`;
  }
  timer = setTimeout(refresh, live ? LIVE_POLL_MS : IDLE_POLL_MS);
}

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
refresh();
