// The aircraft records (built-in and stored) and the form that checks and stores a pasted record.
import { ApiError, api, element, failureText, initApiKey } from "./common.js";

initApiKey();

const body = document.getElementById("aircraft-body");
const state = document.getElementById("aircraft-state");
const form = document.getElementById("aircraft-form");
const text = document.getElementById("aircraft-text");
const errors = document.getElementById("aircraft-errors");
const formState = document.getElementById("aircraft-form-state");

async function load() {
  try {
    const { data } = await api("/api/v1/aircraft");
    body.replaceChildren(
      ...data.map((entry) =>
        element(
          "tr",
          { "data-name": entry.name },
          element("td", {}, element("a", { href: `/aircraft/${encodeURIComponent(entry.name)}`, text: entry.name })),
          element("td", { text: entry.kind }),
          element("td", { text: entry.builtin ? "built in" : "stored" }),
          element("td", { text: entry.description }),
        ),
      ),
    );
    state.textContent = `${data.length} records.`;
  } catch (error) {
    state.textContent = failureText("load the aircraft records", error, null);
  }
}

/** One line per problem, the field's path first (the 422 body of the API or of the parser). */
function showErrors(error) {
  const detail = error instanceof ApiError && error.payload && Array.isArray(error.payload.detail) ? error.payload.detail : null;
  if (!detail) {
    errors.replaceChildren(element("li", { class: "error", text: String(error.message || error) }));
    return;
  }
  errors.replaceChildren(
    ...detail.map((problem) => {
      const field = (problem.loc || []).filter((part) => part !== "body").join(".");
      return element("li", { class: "error", "data-field": field }, element("code", { text: field || "record" }), ` ${problem.msg}`);
    }),
  );
}

form.addEventListener("submit", async (event) => {
  event.preventDefault();
  errors.replaceChildren();
  formState.textContent = "Checking…";
  try {
    const { data: record } = await api("/aircraft/parse", { method: "POST", body: JSON.stringify({ text: text.value }) });
    const { status, data } = await api("/api/v1/aircraft", { method: "POST", body: record });
    formState.textContent = status === 201 ? `Stored ${data.name}.` : `${data.name} was already stored with this content.`;
    load();
  } catch (error) {
    formState.textContent = error instanceof ApiError && error.status === 409 ? error.message : "Not stored.";
    showErrors(error);
  }
});

load();
