// Compare missions: their survival curves on one plot, each named by what differs between the
// requests (the paths whose values are not the same in all of them).
import {
  JobPages,
  PLOT_CONFIG,
  SERIES_COLORS,
  SERIES_DASHES,
  api,
  baseLayout,
  differingPaths,
  element,
  failureText,
  flatten,
  formatInterval,
  formatMinutes,
  formatPercent,
  formatValue,
  initApiKey,
  missionPath,
  pageSize,
  plotlyText,
  plotTheme,
  shortId,
  syncRows,
} from "./common.js";

initApiKey();

const LEGEND_PATHS = 3; // more differences than this go to the table, not the legend

const root = document.getElementById("compare");
const ids = root.dataset.missionIds ? root.dataset.missionIds.split(",") : [];
const state = document.getElementById("compare-state");
const figure = document.getElementById("compare-figure");
const table = document.getElementById("compare-table");

/** Legend names: "clouds.preset = heavy, design.solar_coverage = 0.5"; the label or id when nothing differs. */
function legendNames(missions, paths) {
  return missions.map(({ id, result }) => {
    const flat = flatten(result.request);
    const parts = paths.slice(0, LEGEND_PATHS).map((path) => `${path} = ${formatValue(flat.get(path))}`);
    if (paths.length > LEGEND_PATHS) parts.push("…");
    const named = parts.join(", ");
    return named || result.request.label || shortId(id);
  });
}

function plot(missions, names) {
  const theme = plotTheme();
  const traces = missions.map(({ result }, i) => ({
    name: plotlyText(names[i]),
    x: result.survival.t_min,
    y: result.survival.probability,
    mode: "lines",
    line: { color: SERIES_COLORS[i % SERIES_COLORS.length], dash: SERIES_DASHES[i % SERIES_DASHES.length], width: 2.5 },
    hovertemplate: `${plotlyText(names[i])}<br>t = %{x:.1f} min<br>P(still flying at t) = %{y:.1%}<extra></extra>`,
  }));
  const required = [...new Set(missions.map(({ result }) => result.success.required_duration_min))];
  const layout = baseLayout(theme, {
    xaxis: { title: { text: "Flight time t (min)" }, rangemode: "tozero" },
    yaxis: { title: { text: "P(still flying at t)" }, range: [0, 1.02], tickformat: ".0%" },
    legend: { orientation: "h", y: -0.2 },
    margin: { l: 64, r: 16, t: 16, b: 120 },
    shapes: required.map((t) => ({
      type: "line",
      xref: "x",
      yref: "paper",
      x0: t,
      x1: t,
      y0: 0,
      y1: 1,
      line: { color: theme.marker, width: 1.5, dash: "dash" },
    })),
  });
  figure.hidden = false;
  return window.Plotly.newPlot("compare-plot", traces, layout, PLOT_CONFIG);
}

function differenceTable(missions, paths) {
  const head = element(
    "tr",
    {},
    element("th", { scope: "col", text: "Mission" }),
    ...paths.map((path) => element("th", { scope: "col", text: path })),
    element("th", { scope: "col", class: "num", text: "P(success)" }),
    element("th", { scope: "col", text: "95 % interval" }),
    element("th", { scope: "col", class: "num", text: "Median (min)" }),
  );
  table.tHead.replaceChildren(head);
  table.tBodies[0].replaceChildren(
    ...missions.map(({ id, result }) => {
      const flat = flatten(result.request);
      const name = result.request.label || shortId(id);
      const { probability, ci95, required_duration_min: required } = result.success;
      return element(
        "tr",
        { "data-mission-id": id },
        element("th", { scope: "row" }, element("a", { href: `/missions/${encodeURIComponent(id)}`, text: name })),
        ...paths.map((path) => element("td", { text: formatValue(flat.get(path)) })),
        element("td", { class: "num", text: `${formatPercent(probability)} at ${formatMinutes(required)} min` }),
        element("td", { text: formatInterval(ci95) }),
        element("td", { class: "num", text: formatMinutes(result.flight_time_min.median) }),
      );
    }),
  );
  table.hidden = false;
}

async function compare() {
  if (!ids.length) {
    state.textContent = "Choose two or more finished missions below.";
    return;
  }
  state.textContent = `Loading ${ids.length} mission${ids.length === 1 ? "" : "s"}…`;
  const loaded = await Promise.all(
    ids.map((id) =>
      api(missionPath(id, "/result")).then(
        ({ data }) => ({ id, result: data }),
        (error) => ({ id, error }),
      ),
    ),
  );
  const missions = loaded.filter((m) => m.result);
  const skipped = loaded.filter((m) => m.error).map((m) => `${shortId(m.id)} (${m.error.message})`);
  if (!missions.length) {
    state.textContent = `Nothing to compare: ${skipped.join("; ")}`;
    return;
  }
  const paths = differingPaths(missions.map((m) => m.result.request));
  const names = legendNames(missions, paths);
  differenceTable(missions, paths);
  await plot(missions, names);
  root.dataset.plotted = "true";
  const differs = paths.length ? `They differ in ${paths.join(", ")}.` : "Their requests are the same.";
  state.textContent = `${missions.length} mission${missions.length === 1 ? "" : "s"}. ${differs}` +
    (skipped.length ? ` Left out: ${skipped.join("; ")}.` : "");
}

// The picker: finished missions newest first, older ones page by page along next_cursor.
const picker = new JobPages("/api/v1/missions", { pageSize: pageSize(100), params: { status: "succeeded" } });
const choiceList = document.getElementById("compare-choices");
const choiceRows = new Map();
const more = document.getElementById("compare-more");

function choice(mission) {
  const inputId = `choose-${mission.id}`;
  const row = element(
    "li",
    {},
    element("input", { type: "checkbox", id: inputId, value: mission.id, checked: ids.includes(mission.id) }),
    element("label", { for: inputId, text: ` ${mission.label || shortId(mission.id)}` }),
  );
  return { row };
}

function showChoices(items) {
  syncRows(choiceList, choiceRows, items, { build: choice });
  document.getElementById("compare-choices-empty").hidden = items.length > 0;
  more.hidden = !picker.hasOlder;
}

async function choices(read) {
  more.disabled = true;
  try {
    showChoices(await read());
  } catch (error) {
    document.getElementById("compare-choices-state").textContent = failureText("load the missions", error, null);
  }
  more.disabled = false;
}

more.addEventListener("click", () => choices(() => picker.loadOlder()));

document.getElementById("compare-form").addEventListener("submit", (event) => {
  event.preventDefault();
  const chosen = [...document.querySelectorAll("#compare-choices input:checked")].map((input) => input.value);
  window.location.assign(`/compare?ids=${chosen.map(encodeURIComponent).join(",")}`);
});

choices(() => picker.refresh());
compare();
