// Shared by every dashboard page: the REST client (with the optional API key), formatting,
// and the flattening of request JSON that the mission and compare pages diff.

const KEY_STORAGE = "sortie.apiKey";

export class ApiError extends Error {
  constructor(status, payload) {
    super(describePayload(status, payload));
    this.status = status;
    this.payload = payload;
  }
}

function describePayload(status, payload) {
  if (status === 401) {
    return "This server needs an API key: paste one in the API key box at the top of the page.";
  }
  const detail = payload && typeof payload === "object" ? payload.detail : payload;
  if (typeof detail === "string" && detail) return detail;
  if (Array.isArray(detail)) return detail.map((d) => d.msg).join("; ");
  return `The server answered ${status}.`;
}

function storage() {
  try {
    return window.localStorage;
  } catch {
    return null; // storage disabled: the page still works, without remembering anything
  }
}

export function apiKey() {
  return storage()?.getItem(KEY_STORAGE) || "";
}

/**
 * JSON.parse keeping integers beyond 2^53 (a seed may be up to 2^63 − 1) as their exact digits,
 * where the browser gives the reviver the source text.
 */
function parseJson(text) {
  return JSON.parse(text, (_key, value, context) =>
    typeof value === "number" && Number.isInteger(value) && !Number.isSafeInteger(value) && context?.source
      ? context.source
      : value,
  );
}

/** Call the REST API; resolves to {status, data}, rejects with ApiError on a non-2xx answer. */
export async function api(path, { method = "GET", body } = {}) {
  const headers = { Accept: "application/json" };
  const key = apiKey();
  if (key) headers.Authorization = `Bearer ${key}`;
  const init = { method, headers };
  if (body !== undefined) {
    headers["Content-Type"] = "application/json";
    init.body = typeof body === "string" ? body : JSON.stringify(body);
  }
  const response = await fetch(path, init);
  const text = await response.text();
  let data = null;
  if (text) {
    try {
      data = parseJson(text);
    } catch {
      data = text;
    }
  }
  if (!response.ok) throw new ApiError(response.status, data);
  return { status: response.status, data };
}

export function missionPath(id, suffix = "") {
  return `/api/v1/missions/${encodeURIComponent(id)}${suffix}`;
}

/** The API-key box in the header, shown when the server has keys configured. */
export function initApiKey() {
  const form = document.getElementById("api-key-form");
  if (!form) return;
  const input = document.getElementById("api-key");
  const state = document.getElementById("api-key-state");
  const show = () => {
    state.textContent = apiKey() ? "Key saved in this browser." : "No key: submitting and cancelling need one.";
  };
  form.addEventListener("submit", (event) => {
    event.preventDefault();
    const value = input.value.trim();
    if (value) storage()?.setItem(KEY_STORAGE, value);
    input.value = "";
    show();
  });
  document.getElementById("api-key-forget").addEventListener("click", () => {
    storage()?.removeItem(KEY_STORAGE);
    show();
  });
  show();
}

// ---------------------------------------------------------------- formatting

const numberFormat = new Intl.NumberFormat("en", { maximumFractionDigits: 1, minimumFractionDigits: 1 });
const integerFormat = new Intl.NumberFormat("en");

/** A probability as a percentage with one decimal; the ends say "< 0.1 %" / "> 99.9 %" rather than round to a certainty. */
export function formatPercent(p) {
  if (p === null || p === undefined || Number.isNaN(p)) return "–";
  if (p === 0) return "0 %";
  if (p === 1) return "100 %";
  if (p < 0.0005) return "< 0.1 %";
  if (p > 0.9995) return "> 99.9 %";
  return `${numberFormat.format(p * 100)} %`;
}

export function formatInterval([low, high]) {
  return `${formatPercent(low)} – ${formatPercent(high)}`;
}

export function formatMinutes(value) {
  return numberFormat.format(value);
}

export function formatInteger(value) {
  return integerFormat.format(value);
}

export function formatTimestamp(iso) {
  if (!iso) return "";
  const date = new Date(iso);
  return date.toLocaleString(undefined, { dateStyle: "medium", timeStyle: "short" });
}

export function formatValue(value) {
  if (value === null || value === undefined) return "default";
  if (typeof value === "boolean") return value ? "yes" : "no";
  if (typeof value === "object") return JSON.stringify(value);
  return String(value);
}

export function shortId(id) {
  return id.slice(0, 8);
}

export const LIVE = new Set(["queued", "running"]);

// ---------------------------------------------------------------- request JSON

/** {a: {b: 1}, c: [1, 2]} → Map {"a.b" → 1, "c" → [1, 2]}: leaves of a request, arrays kept whole. */
export function flatten(value, prefix = "", out = new Map()) {
  if (value !== null && typeof value === "object" && !Array.isArray(value)) {
    for (const [key, child] of Object.entries(value)) flatten(child, prefix ? `${prefix}.${key}` : key, out);
  } else {
    out.set(prefix, value);
  }
  return out;
}

export function sameValue(a, b) {
  return JSON.stringify(a) === JSON.stringify(b);
}

/** Paths whose value is not the same in every request (label left out: it names, it does not change). */
export function differingPaths(requests) {
  const flats = requests.map((r) => flatten(r));
  const paths = [];
  const seen = new Set();
  for (const flat of flats) {
    for (const path of flat.keys()) {
      if (seen.has(path) || path === "label") continue;
      seen.add(path);
      const first = flats[0].get(path);
      if (flats.some((f) => !sameValue(f.get(path), first))) paths.push(path);
    }
  }
  return paths;
}

// ---------------------------------------------------------------- plots

/** Plot colours read from the page's style, so the plots follow light and dark themes. */
export function plotTheme() {
  const style = getComputedStyle(document.documentElement);
  const read = (name, fallback) => style.getPropertyValue(name).trim() || fallback;
  return {
    fg: read("--fg", "#1b1f24"),
    muted: read("--muted", "#57606a"),
    grid: read("--grid", "#d8dee4"),
    accent: read("--accent", "#0b5cad"),
    band: read("--band", "rgba(11, 92, 173, 0.18)"),
    marker: read("--marker", "#b3261e"),
    font: read("--font", "system-ui, sans-serif"),
  };
}

export function baseLayout(theme, extra = {}) {
  const axis = { gridcolor: theme.grid, zerolinecolor: theme.grid, linecolor: theme.muted, ticks: "outside" };
  return {
    paper_bgcolor: "rgba(0,0,0,0)",
    plot_bgcolor: "rgba(0,0,0,0)",
    font: { family: theme.font, color: theme.fg, size: 13 },
    margin: { l: 64, r: 16, t: 16, b: 56 },
    hoverlabel: { font: { family: theme.font } },
    ...extra,
    xaxis: { ...axis, ...(extra.xaxis || {}) },
    yaxis: { ...axis, ...(extra.yaxis || {}) },
  };
}

export const PLOT_CONFIG = {
  responsive: true,
  displaylogo: false,
  modeBarButtonsToRemove: ["lasso2d", "select2d"],
};

/** Colour-blind-safe (Okabe–Ito) colours and dashes, so curves differ by more than colour. */
export const SERIES_COLORS = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#F0E442"];
export const SERIES_DASHES = ["solid", "dash", "dot", "dashdot", "longdash", "longdashdot"];

export function element(tag, attributes = {}, ...children) {
  const node = document.createElement(tag);
  for (const [name, value] of Object.entries(attributes)) {
    if (value === false || value === null || value === undefined) continue;
    if (name === "class") node.className = value;
    else if (name === "text") node.textContent = value;
    else node.setAttribute(name, value === true ? "" : value);
  }
  for (const child of children) {
    if (child !== null && child !== undefined) node.append(child);
  }
  return node;
}
