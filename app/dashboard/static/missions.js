// The missions list: newest first, polled while anything is queued or running.
import {
  LIVE,
  api,
  element,
  formatInteger,
  formatMinutes,
  formatPercent,
  formatTimestamp,
  initApiKey,
  missionPath,
  shortId,
} from "./common.js";

initApiKey();

const PAGE = 50;
const MAX_LIMIT = 500; // the API's largest page
const LIVE_POLL_MS = 1000;
const IDLE_POLL_MS = 5000;

const body = document.getElementById("missions-body");
const state = document.getElementById("missions-state");
const empty = document.getElementById("missions-empty");
const more = document.getElementById("missions-more");
const compareButton = document.getElementById("compare-selected");

let limit = PAGE;
let timer = null;
const rows = new Map();
const selected = new Set();

function updateCompareButton() {
  compareButton.disabled = selected.size < 1;
  compareButton.textContent = selected.size ? `Compare selected (${selected.size})` : "Compare selected";
}

compareButton.addEventListener("click", () => {
  window.location.assign(`/compare?ids=${[...selected].map(encodeURIComponent).join(",")}`);
});

function buildRow(mission) {
  const name = mission.label || shortId(mission.id);
  const select = element("input", {
    type: "checkbox",
    "aria-label": `Select mission ${name} for comparison`,
  });
  select.addEventListener("change", () => {
    if (select.checked) selected.add(mission.id);
    else selected.delete(mission.id);
    updateCompareButton();
  });
  const cancel = element("button", { type: "button", class: "danger small", text: "Cancel" });
  cancel.setAttribute("aria-label", `Cancel mission ${name}`);
  cancel.addEventListener("click", () => cancelMission(mission.id, cancel));
  const cells = {
    select: element("td", {}, select),
    name: element("td", {}, element("a", { href: `/missions/${encodeURIComponent(mission.id)}`, text: name })),
    created: element("td", {}, element("time", { datetime: mission.created_at, text: formatTimestamp(mission.created_at) })),
    status: element("td", {}, element("span", { class: "badge" })),
    progress: element("td", { class: "progress-cell" }, element("progress", { max: "1", value: "0" }), element("span")),
    success: element("td", { class: "num" }),
    actions: element("td", {}, cancel),
  };
  if (mission.label) cells.name.append(" ", element("code", { class: "muted", text: shortId(mission.id) }));
  const row = element("tr", { "data-mission-id": mission.id }, ...Object.values(cells));
  return { row, cells, select, cancel };
}

function updateRow(entry, mission) {
  const { cells, select, cancel } = entry;
  const badge = cells.status.firstChild;
  badge.textContent = mission.status;
  badge.className = `badge status-${mission.status}`;
  const [bar, text] = cells.progress.children;
  bar.max = mission.progress.runs_total;
  bar.value = mission.progress.runs_done;
  bar.setAttribute("aria-label", `${Math.round(mission.progress.fraction * 100)} % of the runs done`);
  text.textContent = `${formatInteger(mission.progress.runs_done)} / ${formatInteger(mission.progress.runs_total)}`;
  select.disabled = mission.status !== "succeeded";
  cancel.hidden = !LIVE.has(mission.status);
  const { success } = mission;
  if (success) {
    cells.success.replaceChildren(
      element("strong", { text: formatPercent(success.probability) }),
      element("span", { class: "muted", text: ` ≥ ${formatMinutes(success.required_duration_min)} min` }),
    );
  } else {
    cells.success.textContent = mission.status === "failed" && mission.error ? mission.error : "–";
  }
}

function render(items) {
  const seen = new Set();
  items.forEach((mission, index) => {
    seen.add(mission.id);
    let entry = rows.get(mission.id);
    if (!entry) {
      entry = buildRow(mission);
      rows.set(mission.id, entry);
    }
    updateRow(entry, mission);
    // Move a row only when it is out of place, so focus inside the table survives a refresh.
    if (body.children[index] !== entry.row) body.insertBefore(entry.row, body.children[index] || null);
  });
  for (const [id, entry] of rows) {
    if (seen.has(id)) continue;
    entry.row.remove();
    rows.delete(id);
    selected.delete(id);
  }
  empty.hidden = items.length > 0;
  updateCompareButton();
}

async function refresh() {
  clearTimeout(timer);
  let live = false;
  try {
    const { data } = await api(`/api/v1/missions?limit=${limit}`);
    render(data.items);
    more.hidden = !data.next_cursor || limit >= MAX_LIMIT;
    live = data.items.some((m) => LIVE.has(m.status));
    const running = data.items.filter((m) => LIVE.has(m.status)).length;
    state.textContent = running ? `${running} mission${running === 1 ? "" : "s"} queued or running.` : "";
  } catch (error) {
    state.textContent = `Could not load the missions: ${error.message}`;
  }
  timer = setTimeout(refresh, live ? LIVE_POLL_MS : IDLE_POLL_MS);
}

async function cancelMission(id, button) {
  button.disabled = true;
  try {
    await api(missionPath(id), { method: "DELETE" });
  } catch (error) {
    state.textContent = `Could not cancel mission ${shortId(id)}: ${error.message}`;
  }
  button.disabled = false;
  refresh();
}

more.addEventListener("click", () => {
  limit = Math.min(limit + PAGE, MAX_LIMIT);
  refresh();
});

document.addEventListener("visibilitychange", () => {
  if (document.visibilityState === "visible") refresh();
  else clearTimeout(timer);
});

refresh();
