// The missions list: newest first, polled (faster while anything is queued or running), older
// pages along the API's next_cursor.
import {
  JobPages,
  LIVE,
  api,
  decisionBadge,
  describeMission,
  element,
  failureText,
  formatInteger,
  formatMinutes,
  formatPercent,
  formatTimestamp,
  initApiKey,
  missionPath,
  pageSize,
  poll,
  shortId,
  syncRows,
} from "./common.js";

initApiKey();

const LIVE_POLL_MS = 1000;
const IDLE_POLL_MS = 5000;

const body = document.getElementById("missions-body");
const state = document.getElementById("missions-state");
const empty = document.getElementById("missions-empty");
const more = document.getElementById("missions-more");
const compareButton = document.getElementById("compare-selected");

const list = new JobPages("/api/v1/missions", { pageSize: pageSize(50) });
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
  const description = describeMission(mission.request);
  const name = mission.label || description;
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
  if (mission.label) cells.name.append(element("br"), element("span", { class: "muted", text: description }));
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
    const badge = decisionBadge(mission.decision, mission.decision_reason);
    if (badge) cells.success.append(" ", badge);
  } else {
    cells.success.textContent = mission.status === "failed" && mission.error ? mission.error : "–";
  }
}

function render(items) {
  syncRows(body, rows, items, { build: buildRow, update: updateRow, removed: (id) => selected.delete(id) });
  empty.hidden = items.length > 0;
  more.hidden = !list.hasOlder;
  updateCompareButton();
  const running = items.filter((m) => LIVE.has(m.status)).length;
  state.textContent = running ? `${running} mission${running === 1 ? "" : "s"} queued or running.` : "";
  return running;
}

const follower = poll(async () => (render(await list.refresh()) ? LIVE_POLL_MS : IDLE_POLL_MS), {
  onError: (error, retryMs) => {
    state.textContent = failureText("load the missions", error, retryMs);
  },
});

async function cancelMission(id, button) {
  button.disabled = true;
  try {
    await api(missionPath(id), { method: "DELETE" });
    follower.wake();
  } catch (error) {
    state.textContent = failureText(`cancel mission ${shortId(id)}`, error, null);
  }
  button.disabled = false;
}

more.addEventListener("click", async () => {
  more.disabled = true;
  try {
    render(await list.loadOlder());
  } catch (error) {
    state.textContent = failureText("load older missions", error, null);
  }
  more.disabled = false;
});
