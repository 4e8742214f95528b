// The "Fit clouds" page: upload a measured series, POST /api/v1/cloud-fits, show the fit and its figure.
import { PLOT_CONFIG, api, baseLayout, initApiKey, plotTheme } from "./common.js";

initApiKey();

const form = document.getElementById("fit-form");
const state = document.getElementById("fit-state");
const resultBlock = document.getElementById("fit-result");

const ROWS = [
  ["mean_cloudy_h", "Mean cloudy duration t₀", "h"],
  ["mean_clear_h", "Mean clear duration t₁", "h"],
  ["min_dwell_min", "Minimum dwell t_min", "min"],
  ["k_dni_min", "k_DNI,min", ""],
  ["k_dhi_max", "k_DHI,max", ""],
  ["p_opaque", "P(opaque episode)", ""],
];

function number(x) {
  return Number.isFinite(x) ? x.toFixed(3) : "–";
}

function showFit(fit) {
  const body = document.querySelector("#fit-table tbody");
  body.replaceChildren(
    ...ROWS.map(([key, label, unit]) => {
      const tr = document.createElement("tr");
      tr.dataset.param = key;
      const [low, high] = fit.ci95[key];
      for (const text of [label, `${number(fit[key])} ${unit}`.trim(), `${number(low)} – ${number(high)}`]) {
        tr.append(Object.assign(document.createElement("td"), { textContent: text }));
      }
      return tr;
    }),
  );
  document.getElementById("fit-meta").textContent =
    `${fit.hours_used.toFixed(0)} daylight hours on a ${fit.step_min} min grid (${fit.source === "ghi" ? "from GHI" : "from DNI and DHI"}); ` +
    `${fit.episodes.cloudy} cloudy and ${fit.episodes.clear} clear episodes.`;
  document.getElementById("fit-use").href = `/?clouds=${encodeURIComponent(JSON.stringify(fit.clouds))}`;
  resultBlock.hidden = false;
  const theme = plotTheme();
  const step = fit.plot.step_min;
  const traces = [];
  for (const [state, axis] of [["cloudy", "x"], ["clear", "x2"]]) {
    const data = fit.plot[state];
    const minutes = data.length_steps.map((k) => k * step);
    traces.push({ type: "bar", name: `${state}: observed`, x: minutes, y: data.observed, xaxis: axis, yaxis: axis === "x" ? "y" : "y2" });
    traces.push({ mode: "lines+markers", name: `${state}: fitted`, x: minutes, y: data.fitted, xaxis: axis, yaxis: axis === "x" ? "y" : "y2" });
  }
  const layout = baseLayout(theme, {
    grid: { rows: 1, columns: 2, pattern: "independent" },
    xaxis: { title: { text: "Cloudy episode (min)" } },
    xaxis2: { title: { text: "Clear episode (min)" } },
    yaxis: { title: { text: "Episodes" } },
    legend: { orientation: "h", y: -0.25 },
  });
  return window.Plotly.newPlot("fit-plot", traces, layout, PLOT_CONFIG);
}

form.addEventListener("submit", async (event) => {
  event.preventDefault();
  const file = document.getElementById("fit-file").files[0];
  if (!file) {
    state.textContent = "Choose a CSV file first.";
    return;
  }
  state.textContent = "Fitting…";
  const body = {
    latitude_deg: Number(document.getElementById("fit-lat").value),
    longitude_deg: Number(document.getElementById("fit-lon").value),
    timezone: document.getElementById("fit-tz").value.trim() || "UTC",
    elevation_m: Number(document.getElementById("fit-elevation").value || 0),
    csv: await file.text(),
  };
  try {
    const { data } = await api("/api/v1/cloud-fits", { method: "POST", body });
    await showFit(data);
    state.textContent = "Done.";
    document.getElementById("fit-result").dataset.plotted = "true";
  } catch (error) {
    const detail = error.payload?.detail;
    state.textContent = Array.isArray(detail) ? detail.map((d) => `${d.loc.at(-1)}: ${d.msg}`).join("; ") : error.message;
  }
});
