// One aircraft record: its power-required curve and polar, and the record as POST takes it.
import { PLOT_CONFIG, api, baseLayout, failureText, initApiKey, plotTheme } from "./common.js";

initApiKey();

const root = document.getElementById("aircraft-record");
const name = root.dataset.name;
const state = document.getElementById("record-state");

async function show() {
  const path = `/api/v1/aircraft/${encodeURIComponent(name)}`;
  try {
    const [{ data: record }, { data: curve }] = await Promise.all([api(path), api(`${path}/power-curve`)]);
    document.getElementById("aircraft-kind").textContent = record.kind || "six_dof";
    document.getElementById("record-json").textContent = JSON.stringify(record, null, 2);
    const theme = plotTheme();
    const power = {
      name: "P level",
      x: curve.airspeed_ms,
      y: curve.electric_w,
      mode: "lines+markers",
      line: { color: theme.accent, width: 2.5 },
      hovertemplate: "V = %{x:.1f} m/s<br>P = %{y:.1f} W<extra></extra>",
    };
    const polar = {
      name: "polar",
      x: curve.cd,
      y: curve.cl,
      mode: "lines+markers",
      line: { color: theme.accent, width: 2.5 },
      hovertemplate: "C_D = %{x:.4f}<br>C_L = %{y:.3f}<extra></extra>",
    };
    await Promise.all([
      window.Plotly.newPlot("power-plot", [power], baseLayout(theme, {
        xaxis: { title: { text: "Airspeed (m/s)" } },
        yaxis: { title: { text: "Electric power (W)" }, rangemode: "tozero" },
      }), PLOT_CONFIG),
      window.Plotly.newPlot("polar-plot", [polar], baseLayout(theme, {
        xaxis: { title: { text: "C_D" } },
        yaxis: { title: { text: "C_L" } },
      }), PLOT_CONFIG),
    ]);
    state.textContent = `At ${curve.air_density_kgm3.toFixed(3)} kg/m³.`;
    root.dataset.plotted = "true";
  } catch (error) {
    state.textContent = error.status === 404 ? `There is no aircraft record ${name}.` : failureText("load the record", error, null);
  }
}

show();
