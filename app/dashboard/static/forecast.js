// Cloud forecasts in the dashboard: reading what the operator pastes (an Open-Meteo response or an
// hourly table) as clouds.forecast, and the cover on the mission clock for the survival plot.
// The clock conversion is the one of docs/model.md §4.2.1 (simcore/mission.py cloud_forecast).

const LAYERS = ["low", "mid", "high"];

/** clouds.forecast from a pasted value: a raw Open-Meteo response is wrapped, a bare list is the hourly table. */
export function asForecast(value) {
  if (value === null || typeof value !== "object") return value;
  if (Array.isArray(value)) return { hourly: value };
  if ("hourly_units" in value || (value.hourly && !Array.isArray(value.hourly) && "time" in value.hourly)) {
    return { open_meteo: value };
  }
  return value;
}

/** The forecast hours ({time, cloud_cover_pct, …}) and their UTC offset [s] (null: LST). */
export function forecastHours(forecast) {
  if (!forecast) return { hours: [], offset: null };
  if (forecast.hourly) return { hours: forecast.hourly, offset: forecast.utc_offset_seconds ?? null };
  const response = forecast.open_meteo ?? {};
  const h = response.hourly ?? {};
  const hours = (h.time ?? []).map((time, i) => ({
    time,
    cloud_cover_pct: h.cloud_cover?.[i] ?? null,
    cloud_cover_low_pct: h.cloud_cover_low?.[i] ?? null,
    cloud_cover_mid_pct: h.cloud_cover_mid?.[i] ?? null,
    cloud_cover_high_pct: h.cloud_cover_high?.[i] ?? null,
    temperature_c: h.temperature_2m?.[i] ?? null,
  }));
  return { hours: hours.filter((hour) => hour.cloud_cover_pct !== null), offset: response.utc_offset_seconds ?? 0 };
}

function clockMs(text) {
  const [date, time] = text.split("T");
  const [y, m, d] = date.split("-").map(Number);
  const [hh, mm] = (time ?? "00:00").split(":").map(Number);
  return Date.UTC(y, m - 1, d, hh, mm);
}

/** Cover steps on the mission clock: [{start_min, end_min, cover_pct}] for a MissionRequest. */
export function coverOnMissionClock(request, result = null) {
  const { hours, offset } = forecastHours(request?.clouds?.forecast);
  if (!hours.length) return [];
  // Both the forecast hours and the take-off in UTC: forecast times are on the clock of their UTC
  // offset (none: local standard time), the take-off as the result states it on both clocks.
  const meridianS = (result?.standard_meridian_deg ?? request.location.standard_meridian_deg ?? 0) * 240;
  const takeoffUtcMs =
    result?.start_date_local && result?.start_time_local && result?.utc_offset
      ? clockMs(`${result.start_date_local}T${result.start_time_local}`) - offsetSeconds(result.utc_offset) * 1000
      : clockMs(`${request.date}T${request.start_time_lst}`) - meridianS * 1000;
  return hours.map((hour) => {
    const hourUtcMs = clockMs(hour.time) - (offset === null ? meridianS : offset) * 1000;
    const start = (hourUtcMs - takeoffUtcMs) / 60000;
    return { start_min: start, end_min: start + 60, cover_pct: hour.cloud_cover_pct };
  });
}

/** "+02:00" → 7200 (seconds east of UTC). */
function offsetSeconds(text) {
  const sign = text.startsWith("-") ? -1 : 1;
  const [hh, mm] = text.replace(/^[+-]/, "").split(":").map(Number);
  return sign * (hh * 3600 + (mm || 0) * 60);
}

// ---------------------------------------------------------------- the hourly table editor

const COLUMNS = [
  ["time", "Time (local)", "text"],
  ["cloud_cover_pct", "Cover %", "number"],
  ...LAYERS.map((layer) => [`cloud_cover_${layer}_pct`, `${layer[0].toUpperCase()}${layer.slice(1)} %`, "number"]),
  ["temperature_c", "T °C", "number"],
];

/**
 * An editable hourly table bound to the forecast textarea: "Edit as table" shows the hours of what
 * is pasted there (Open-Meteo or hourly); every edit writes {"hourly": […]} back into the textarea.
 */
export function attachForecastTable(textarea, onChange = () => {}) {
  const box = document.createElement("div");
  box.className = "forecast-table";
  const button = document.createElement("button");
  button.type = "button";
  button.className = "secondary";
  button.id = "forecast-edit-table";
  button.textContent = "Edit as hourly table";
  const add = document.createElement("button");
  add.type = "button";
  add.className = "secondary";
  add.id = "forecast-add-hour";
  add.textContent = "Add an hour";
  add.hidden = true;
  const table = document.createElement("table");
  table.id = "forecast-table";
  table.hidden = true;
  textarea.after(box);
  box.append(button, add, table);

  let state = { episode_h: 2.5, utc_offset_seconds: null, hours: [] };

  function write() {
    const forecast = { hourly: state.hours, episode_h: state.episode_h };
    if (state.utc_offset_seconds !== null) forecast.utc_offset_seconds = state.utc_offset_seconds;
    textarea.value = JSON.stringify(forecast);
    onChange();
  }

  function render() {
    table.replaceChildren();
    const head = table.createTHead().insertRow();
    for (const [, title] of COLUMNS) head.append(Object.assign(document.createElement("th"), { textContent: title }));
    const body = table.createTBody();
    state.hours.forEach((hour, row) => {
      const tr = body.insertRow();
      for (const [key, title, kind] of COLUMNS) {
        const input = Object.assign(document.createElement("input"), { type: kind, value: hour[key] ?? "" });
        if (kind === "number") input.step = "any";
        input.setAttribute("aria-label", `${title}, hour ${row + 1}`);
        input.addEventListener("change", () => {
          const raw = input.value.trim();
          hour[key] = kind === "number" ? (raw === "" ? null : Number(raw)) : raw;
          write();
        });
        tr.insertCell().append(input);
      }
    });
  }

  button.addEventListener("click", () => {
    let value = null;
    try {
      value = textarea.value.trim() ? asForecast(JSON.parse(textarea.value)) : null;
    } catch {
      value = null;
    }
    const { hours, offset } = forecastHours(value);
    state = {
      episode_h: value?.episode_h ?? 2.5,
      utc_offset_seconds: offset,
      hours: hours.map((hour) => ({ ...hour })),
    };
    if (!state.hours.length) state.hours.push({ time: "", cloud_cover_pct: 50 });
    table.hidden = false;
    add.hidden = false;
    render();
    write();
  });

  add.addEventListener("click", () => {
    const last = state.hours.at(-1);
    const next = { ...last };
    if (last?.time) {
      const t = new Date(clockMs(last.time) + 3600_000).toISOString();
      next.time = t.slice(0, 16);
    }
    state.hours.push(next);
    render();
    write();
  });
}
